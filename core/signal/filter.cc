#include "core/signal/filter.h"

#include <cmath>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/polynomial.h"

namespace fftune {
namespace {

void require_filterable(const StateSpace& sys, const Signal& u) {
  FFTUNE_CHECK_ARG(sys.time_base().is_discrete(), "system", "filtering needs a discrete-time system");
  require_sample_time(u, sys.time_base().sample_time_s(), "signal");
  FFTUNE_CHECK_ARG(u.channels() == sys.inputs(), "signal",
                   "has " + std::to_string(u.channels()) + " channels but the system has " +
                       std::to_string(sys.inputs()) + " inputs");
}

/// Runs x ← A x + B u, y = C x + D u over the samples (rows) of `in` (N × m) in the order given
/// by `forward`, into a new N × p signal. Works on the signal's own storage: no transposed copies
/// (at N = 10⁶ each extra 8 MB buffer costs more in page faults than the recursion itself).
Signal filter_state_space(const StateSpace& sys, const Signal& u, bool forward) {
  require_filterable(sys, u);
  const Eigen::MatrixXd& in = u.samples();
  const Eigen::Index N = in.rows();
  const int n = sys.states(), m = sys.inputs(), p = sys.outputs();
  Eigen::MatrixXd out(N, p);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x_next(n), uk(m), yk(p);
  const Eigen::MatrixXd& A = sys.A();
  const Eigen::MatrixXd& B = sys.B();
  const Eigen::MatrixXd& C = sys.C();
  const Eigen::MatrixXd& D = sys.D();
  for (Eigen::Index step = 0; step < N; ++step) {
    const Eigen::Index k = forward ? step : N - 1 - step;
    uk = in.row(k).transpose();
    yk.noalias() = D * uk;
    if (n > 0) {
      yk.noalias() += C * x;
      x_next.noalias() = A * x;
      x_next.noalias() += B * uk;
      x.swap(x_next);
    }
    out.row(k) = yk.transpose();
  }
  return Signal(std::move(out), u.sample_time_s());
}

}  // namespace

Signal filter_causal(const StateSpace& sys, const Signal& u) { return filter_state_space(sys, u, true); }

Signal filter_anticausal(const StateSpace& sys, const Signal& u) { return filter_state_space(sys, u, false); }

Signal filter_causal(const TransferFunction& tf, const Signal& u) {
  FFTUNE_CHECK_ARG(tf.time_base().is_discrete(), "system", "filtering needs a discrete-time transfer function");
  FFTUNE_CHECK_ARG(tf.relative_degree() >= 0, "system", "an improper (non-causal) transfer function cannot be run causally");
  require_sample_time(u, tf.time_base().sample_time_s(), "signal");
  // Normalize to a0 = 1 and equal lengths: b0 + b1 z^-1 + … over 1 + a1 z^-1 + ….
  const Eigen::Index order = tf.den().size() - 1;
  const double a0 = tf.den()(0);
  const Eigen::VectorXd a = tf.den() / a0;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(order + 1);
  b.tail(tf.num().size()) = tf.num() / a0;
  const Eigen::Index N = u.length();
  Eigen::MatrixXd y(N, u.channels());
  Eigen::VectorXd w(order + 1);
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    w.setZero();
    const double* in = u.samples().col(c).data();
    double* out = y.col(c).data();
    for (Eigen::Index k = 0; k < N; ++k) {
      const double x = in[k];
      const double yk = b(0) * x + w(0);
      for (Eigen::Index i = 0; i + 1 < order; ++i) w(i) = w(i + 1) + b(i + 1) * x - a(i + 1) * yk;
      if (order > 0) w(order - 1) = b(order) * x - a(order) * yk;
      out[k] = yk;
    }
  }
  return Signal(std::move(y), u.sample_time_s());
}

Signal filter_fir_centered(const Eigen::Ref<const Eigen::VectorXd>& taps, const Signal& u, FirEdge edge) {
  FFTUNE_CHECK_ARG(taps.size() % 2 == 1, "taps", "need odd length 2M+1, got " + std::to_string(taps.size()));
  require_finite(taps, "taps");
  const Eigen::Index M = taps.size() / 2;
  const Eigen::Index N = u.length();
  const double total = taps.sum();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, u.channels());
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    const double* in = u.samples().col(c).data();
    double* out = y.col(c).data();
    for (Eigen::Index k = 0; k < N; ++k) {
      // y[k] = Σ_i λ_i u[k − i], i = −M … M; taps(i + M) = λ_i.
      const Eigen::Index i_min = std::max(-M, k - (N - 1));
      const Eigen::Index i_max = std::min(M, k);
      double acc = 0.0;
      double used = 0.0;
      for (Eigen::Index i = i_min; i <= i_max; ++i) {
        acc += taps(i + M) * in[k - i];
        used += taps(i + M);
      }
      if (edge == FirEdge::kRenormalize && (i_min > -M || i_max < M) && used != 0.0) acc *= total / used;
      out[k] = acc;
    }
  }
  return Signal(std::move(y), u.sample_time_s());
}

Signal filter_zero_phase_fir(const Eigen::Ref<const Eigen::VectorXd>& taps, const Signal& u, FirEdge edge) {
  FFTUNE_CHECK_ARG(taps.size() % 2 == 1, "taps", "need odd length 2M+1, got " + std::to_string(taps.size()));
  const double scale = taps.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < taps.size() / 2; ++i) {
    FFTUNE_CHECK_ARG(std::abs(taps(i) - taps(taps.size() - 1 - i)) <= 1e-12 * scale, "taps",
                     "not symmetric: taps[" + std::to_string(i) + "] = " + format_number(taps(i)) + " but taps[" +
                         std::to_string(taps.size() - 1 - i) + "] = " + format_number(taps(taps.size() - 1 - i)));
  }
  return filter_fir_centered(taps, u, edge);
}

Signal shift_forward(const Signal& u, int steps) {
  const Eigen::Index N = u.length();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, u.channels());
  const Eigen::Index d = steps;
  if (d >= 0) {
    if (d < N) y.topRows(N - d) = u.samples().bottomRows(N - d);
  } else {
    const Eigen::Index s = -d;
    if (s < N) y.bottomRows(N - s) = u.samples().topRows(N - s);
  }
  return Signal(std::move(y), u.sample_time_s());
}

Signal shift_forward(const Signal& u, const Eigen::Ref<const Eigen::VectorXi>& steps) {
  FFTUNE_CHECK_ARG(steps.size() == u.channels(), "steps",
                   "has " + std::to_string(steps.size()) + " entries for " + std::to_string(u.channels()) + " channels");
  Eigen::MatrixXd y(u.length(), u.channels());
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    const Signal one(u.samples().col(c), u.sample_time_s());
    y.col(c) = shift_forward(one, steps(c)).samples().col(0);
  }
  return Signal(std::move(y), u.sample_time_s());
}

}  // namespace fftune
