#include "core/signal/filter.h"

#include <cmath>
#include <utility>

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
/// (at N = 10⁶ each extra 8 MB buffer costs more in page faults than the recursion itself). The
/// per-sample products are plain loops over the column-major matrices: for the small systems
/// filtered here (1–10 states per channel) Eigen's dynamic-size matrix–vector products spend
/// more in their dispatch than in the arithmetic (A/B in docs/performance.md: 1.2–1.3× at 10
/// states, 2.5× at 2; at 20 states Eigen's blocked product is 10 % faster).
/// x_next = A x + B u for column-major A (n × n) and B (n × m); x_next shares no memory with
/// the others.
void step_state(const double* __restrict A, const double* __restrict B, const double* __restrict x,
                const double* __restrict u, double* __restrict x_next, Eigen::Index n, Eigen::Index m) {
  for (Eigen::Index i = 0; i < n; ++i) x_next[i] = m > 0 ? B[i] * u[0] : 0.0;
  for (Eigen::Index j = 1; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) x_next[i] += B[i + j * n] * u[j];
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xj = x[j];
    for (Eigen::Index i = 0; i < n; ++i) x_next[i] += A[i + j * n] * xj;
  }
}

Signal filter_state_space(const StateSpace& sys, const Signal& u, bool forward) {
  require_filterable(sys, u);
  const Eigen::MatrixXd& in = u.samples();
  const Eigen::Index N = in.rows();
  const Eigen::Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  Eigen::MatrixXd out(N, p);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x_next(n), uk(m);
  const double* A = sys.A().data();
  const double* B = sys.B().data();
  const double* C = sys.C().data();
  const double* D = sys.D().data();
  const double* u_in = in.data();
  double* y_out = out.data();
  double* xs = x.data();
  double* xn = x_next.data();
  double* us = uk.data();
  for (Eigen::Index step = 0; step < N; ++step) {
    const Eigen::Index k = forward ? step : N - 1 - step;
    for (Eigen::Index j = 0; j < m; ++j) us[j] = u_in[k + j * N];
    for (Eigen::Index i = 0; i < p; ++i) {
      double y = 0.0;
      for (Eigen::Index j = 0; j < m; ++j) y += D[i + j * p] * us[j];
      for (Eigen::Index j = 0; j < n; ++j) y += C[i + j * p] * xs[j];
      y_out[k + i * N] = y;
    }
    if (n == 0) continue;
    step_state(A, B, xs, us, xn, n, m);
    std::swap(xs, xn);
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
