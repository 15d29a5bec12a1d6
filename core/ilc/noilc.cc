#include "core/ilc/noilc.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/LU>
#include <algorithm>
#include <vector>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"

namespace fftune {
namespace {

struct Aligned {
  int shift;            // r
  Eigen::MatrixXd Ct;   // C A^r
  Eigen::MatrixXd Dt;   // C A^{r−1} B (or D if r = 0)
};

void check(const StateSpace& G, const Signal& u, const Signal& e, const NoilcWeights& w) {
  FFTUNE_CHECK_ARG(G.time_base().is_discrete(), "process", "must be discrete-time");
  FFTUNE_CHECK_ARG(u.channels() == G.inputs(), "u", "has " + std::to_string(u.channels()) + " channels, the process " +
                                                         std::to_string(G.inputs()) + " inputs");
  FFTUNE_CHECK_ARG(e.channels() == G.outputs(), "e", "has " + std::to_string(e.channels()) + " channels, the process " +
                                                         std::to_string(G.outputs()) + " outputs");
  FFTUNE_CHECK_ARG(u.length() == e.length() && u.length() > 0, "e", "must have the length of u (" + std::to_string(u.length()) + ")");
  FFTUNE_CHECK_ARG(std::isfinite(w.we) && w.we > 0, "we", "must be > 0, got " + format_number(w.we));
  FFTUNE_CHECK_ARG(std::isfinite(w.wu) && w.wu >= 0, "wu", "must be >= 0, got " + format_number(w.wu));
  FFTUNE_CHECK_ARG(std::isfinite(w.wdu) && w.wdu >= 0, "wdu", "must be >= 0, got " + format_number(w.wdu));
}

Aligned align(const StateSpace& G) {
  const Eigen::VectorXi r = G.relative_degrees();
  int shift = std::numeric_limits<int>::max();
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (r(i) >= 0) shift = std::min(shift, r(i));
  }
  FFTUNE_CHECK_ARG(shift != std::numeric_limits<int>::max(), "process", "does not respond to its inputs");
  Aligned a{shift, G.C(), G.D()};
  if (shift > 0) {
    Eigen::MatrixXd CAk = G.C();  // C A^{k}
    for (int k = 1; k < shift; ++k) CAk = CAk * G.A();
    a.Dt = CAk * G.B();
    a.Ct = CAk * G.A();
  }
  return a;
}

/// w_u floored at kInputWeightFloor · w_e · Σ‖h_k‖² (noilc.h).
constexpr double kInputWeightFloor = 1e-12;

double input_weight(const StateSpace& G, const Aligned& a, const NoilcWeights& w) {
  double energy = a.Dt.squaredNorm();
  Eigen::MatrixXd AkB = G.B();
  for (int k = 0; k <= 2 * G.states() + 1; ++k) {
    energy += (a.Ct * AkB).squaredNorm();
    AkB = G.A() * AkB;
  }
  return std::max(w.wu, kInputWeightFloor * w.we * energy);
}

/// ẽ[k] = e[k + r], zero beyond the trial, and the weight per sample (0 for the last r).
Eigen::MatrixXd shifted_error(const Signal& e, int r) {
  const Eigen::Index N = e.length();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(N, e.channels());
  if (r < N) out.topRows(N - r) = e.samples().bottomRows(N - r);
  return out;
}

}  // namespace

Signal noilc_update_lifted(const StateSpace& G, const Signal& u_i, const Signal& e_i, const NoilcWeights& w) {
  check(G, u_i, e_i, w);
  const Eigen::Index N = u_i.length();
  FFTUNE_CHECK_ARG(N * G.inputs() <= 4000, "signal", "the lifted oracle is limited to 4000 samples × inputs (it needs 3 (N m)² memory)");
  const Aligned a = align(G);
  const int m = G.inputs(), p = G.outputs();
  // G̃ block (k, j) = C̃ A^{k−j−1} B for k > j, D̃ for k = j: output sample k (ẽ index) vs input j.
  std::vector<Eigen::MatrixXd> h(static_cast<std::size_t>(N));
  h[0] = a.Dt;
  Eigen::MatrixXd AkB = G.B();
  for (Eigen::Index k = 1; k < N; ++k) {
    h[static_cast<std::size_t>(k)] = a.Ct * AkB;
    AkB = G.A() * AkB;
  }
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N * p, N * m);
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j <= k; ++j) L.block(k * p, j * m, p, m) = h[static_cast<std::size_t>(k - j)];
  // Stacked vectors, sample-major.
  const Eigen::MatrixXd et = shifted_error(e_i, a.shift);
  Eigen::VectorXd ev(N * p), uv(N * m), we(N * p);
  for (Eigen::Index k = 0; k < N; ++k) {
    ev.segment(k * p, p) = et.row(k).transpose();
    uv.segment(k * m, m) = u_i.samples().row(k).transpose();
    we.segment(k * p, p).setConstant(k + a.shift < N ? w.we : 0.0);
  }
  // min ‖√W_e (G̃Δ − ẽ)‖² + w_u ‖u_i + Δ‖² + w_du ‖Δ‖² as one stacked least squares, by a complete
  // orthogonal decomposition (not the normal equations, whose condition is the square); w_u is
  // floored as in the Riccati form (input_weight), so the stacked matrix has full column rank.
  const double wu = input_weight(G, a, w);
  const Eigen::Index n = N * m, rows = N * p + (wu > 0 ? n : 0) + (w.wdu > 0 ? n : 0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  const Eigen::VectorXd sw = we.cwiseSqrt();
  A.topRows(N * p) = sw.asDiagonal() * L;
  b.head(N * p) = sw.cwiseProduct(ev);
  Eigen::Index at = N * p;
  if (wu > 0) {
    A.block(at, 0, n, n).diagonal().setConstant(std::sqrt(wu));
    b.segment(at, n) = -std::sqrt(wu) * uv;
    at += n;
  }
  if (w.wdu > 0) A.block(at, 0, n, n).diagonal().setConstant(std::sqrt(w.wdu));
  const Eigen::VectorXd delta = A.completeOrthogonalDecomposition().solve(b);
  Eigen::MatrixXd out(N, m);
  for (Eigen::Index k = 0; k < N; ++k) out.row(k) = (uv.segment(k * m, m) + delta.segment(k * m, m)).transpose();
  return Signal(std::move(out), u_i.sample_time_s());
}

Signal noilc_update(const StateSpace& G, const Signal& u_i, const Signal& e_i, const NoilcWeights& w) {
  check(G, u_i, e_i, w);
  const Eigen::Index N = u_i.length();
  const Aligned al = align(G);
  const double wu = input_weight(G, al, w);
  const int n = G.states(), m = G.inputs();
  const Eigen::MatrixXd& A = G.A();
  const Eigen::MatrixXd& B = G.B();
  const Eigen::MatrixXd& C = al.Ct;
  const Eigen::MatrixXd& D = al.Dt;
  const Eigen::MatrixXd et = shifted_error(e_i, al.shift);
  const Eigen::MatrixXd At = A.transpose(), Bt = B.transpose(), Ctt = C.transpose(), Dtt = D.transpose();
  // Backward pass. V_k(x) = xᵀP x + 2 pᵀx; per step minimize over Δ
  //   w (C x + D Δ − ẽ)ᵀ(C x + D Δ − ẽ) + w_u ‖a + Δ‖² + w_du ‖Δ‖² + V_{k+1}(A x + B Δ).
  // Δ = K x + κ. Once P has converged (to machine precision) the gain repeats: every step then
  // shares the last computed K (gain_of[k] indexes `gains`), so memory is O(N m) plus a few gains.
  std::vector<Eigen::MatrixXd> gains;
  std::vector<std::size_t> gain_of(static_cast<std::size_t>(N));
  Eigen::MatrixXd kappa(m, N);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd pv = Eigen::VectorXd::Zero(n), pv_next(n), hu(m), kap(m);
  Eigen::MatrixXd Huu, Hux, Pn, PB, PA;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  bool frozen = false;        // P stopped changing: reuse the gain
  double frozen_weight = -1;  // the weight it froze for
  const Eigen::MatrixXd& U = u_i.samples();
  for (Eigen::Index k = N - 1; k >= 0; --k) {
    const double wk = k + al.shift < N ? w.we : 0.0;
    if (!(frozen && wk == frozen_weight)) {
      frozen = false;
      PB.noalias() = P * B;
      PA.noalias() = P * A;
      Huu.noalias() = wk * Dtt * D;
      Huu.noalias() += Bt * PB;
      Huu.diagonal().array() += wu + w.wdu;
      Hux.noalias() = wk * Dtt * C;
      Hux.noalias() += Bt * PA;
      ldlt.compute(Huu);
      if (ldlt.info() != Eigen::Success) throw NumericalFailure("NOILC Riccati step is singular (add wu or wdu)");
      gains.push_back(-ldlt.solve(Hux));
      Pn.noalias() = wk * Ctt * C;
      Pn.noalias() += At * PA;
      Pn.noalias() += Hux.transpose() * gains.back();
      Pn = 0.5 * (Pn + Pn.transpose());
      if ((Pn - P).norm() <= 1e-15 * std::max(1e-300, Pn.norm())) {
        frozen = true;
        frozen_weight = wk;
      }
      P.swap(Pn);
    }
    gain_of[static_cast<std::size_t>(k)] = gains.size() - 1;
    // h_u = −w Dᵀ r + w_u a + Bᵀ p;  κ = −Huu⁻¹ h_u;  p_k = −w Cᵀ r + Aᵀ p + Huxᵀ κ
    hu.noalias() = wu * U.row(k).transpose();
    hu.noalias() -= wk * Dtt * et.row(k).transpose();
    hu.noalias() += Bt * pv;
    kap = -ldlt.solve(hu);
    kappa.col(k) = kap;
    pv_next.noalias() = At * pv;
    pv_next.noalias() -= wk * Ctt * et.row(k).transpose();
    pv_next.noalias() += Hux.transpose() * kap;
    pv.swap(pv_next);
  }
  // Forward pass from x(0) = 0.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x_next(n), delta(m);
  Eigen::MatrixXd out(N, m);
  for (Eigen::Index k = 0; k < N; ++k) {
    delta.noalias() = gains[gain_of[static_cast<std::size_t>(k)]] * x;
    delta += kappa.col(k);
    out.row(k) = U.row(k) + delta.transpose();
    x_next.noalias() = A * x;
    x_next.noalias() += B * delta;
    x.swap(x_next);
  }
  return Signal(std::move(out), u_i.sample_time_s());
}

double hinf_norm_on_grid(const StateSpace& process) {
  FFTUNE_CHECK_ARG(process.time_base().is_discrete(), "process", "must be discrete-time");
  double peak = 0.0;
  const int points = 4096;
  for (int i = 1; i <= points; ++i) {
    const double omega = std::numbers::pi * static_cast<double>(i) / points;
    const Eigen::MatrixXcd g = process.evaluate(std::polar(1.0, omega));
    peak = std::max(peak, Eigen::JacobiSVD<Eigen::MatrixXcd>(g).singularValues()(0));
  }
  return peak;
}

NoilcWeightChoice noilc_weights_within(const StateSpace& process, const std::vector<Signal>& feedback_errors,
                                       const Eigen::Ref<const Eigen::VectorXd>& limit, const NoilcWeights& base, int iterations,
                                       double margin, const std::optional<NoilcNoise>& noise) {
  FFTUNE_CHECK_ARG(iterations >= 1, "iterations", "must be >= 1");
  return noilc_weights_within(process, feedback_errors, limit, base, std::vector<int>(feedback_errors.size(), iterations), margin, noise);
}

NoilcWeightChoice noilc_weights_within(const StateSpace& process, const std::vector<Signal>& feedback_errors,
                                       const Eigen::Ref<const Eigen::VectorXd>& limit, const NoilcWeights& base,
                                       const std::vector<int>& iterations, double margin, const std::optional<NoilcNoise>& noise) {
  FFTUNE_CHECK_ARG(limit.size() == process.inputs() && (limit.array() > 0.0).all() && limit.allFinite(), "limit",
                   "needs one positive limit per input (" + std::to_string(process.inputs()) + ")");
  FFTUNE_CHECK_ARG(margin > 0.0 && margin <= 1.0, "margin", "must be in (0, 1], got " + format_number(margin));
  FFTUNE_CHECK_ARG(!feedback_errors.empty(), "e", "no error to predict from");
  FFTUNE_CHECK_ARG(iterations.size() == feedback_errors.size() &&
                       std::all_of(iterations.begin(), iterations.end(), [](int n) { return n >= 1; }),
                   "iterations", "needs one count >= 1 per error");
  if (noise) {
    FFTUNE_CHECK_ARG(noise->std.size() == process.outputs() && noise->sensitivity.inputs() == process.outputs() &&
                         noise->sensitivity.outputs() == process.outputs() && (noise->std.array() >= 0.0).all(),
                     "noise", "needs an outputs × outputs sensitivity and one σ ≥ 0 per output");
  }
  const double scale = base.we * std::pow(hinf_norm_on_grid(process), 2);
  std::vector<double> grid;
  if (base.wu > 0) grid.push_back(base.wu);
  for (int e = -12; e <= 0; ++e) {
    const double wu = std::pow(10.0, e) * scale;
    if (wu > base.wu) grid.push_back(wu);
  }
  NoilcWeightChoice choice;
  for (double wu : grid) {
    NoilcWeights w = base;
    w.wu = wu;
    // The predicted peak |u_k,i| / limit_i over the schedule.
    double worst = 0.0;
    Signal u = Signal::zeros(feedback_errors.front().length(), process.inputs(), feedback_errors.front().sample_time_s());
    std::uint64_t draw = 0;
    for (std::size_t j = 0; j < feedback_errors.size(); ++j) {
      const Signal& e0 = feedback_errors[j];
      require_compatible(e0, u, "e");
      Signal e(e0.samples() - filter_causal(process, u).samples(), e0.sample_time_s());
      for (int i = 0; i < iterations[j]; ++i) {
        Signal measured = e;
        if (noise && noise->std.maxCoeff() > 0.0) {
          Eigen::MatrixXd v = seeded_normal(e.length(), e.channels(), noise->seed + draw++);
          for (Eigen::Index c = 0; c < v.cols(); ++c) v.col(c) *= noise->std(c);
          measured = Signal(e.samples() - filter_causal(noise->sensitivity, Signal(v, e.sample_time_s())).samples(), e.sample_time_s());
        }
        const Signal next = noilc_update(process, u, measured, w);
        const Signal du(next.samples() - u.samples(), u.sample_time_s());
        e = Signal(e.samples() - filter_causal(process, du).samples(), e.sample_time_s());
        u = next;
        for (Eigen::Index c = 0; c < u.channels(); ++c) worst = std::max(worst, u.samples().col(c).cwiseAbs().maxCoeff() / limit(c));
      }
    }
    choice = {w, wu / scale, worst, worst <= margin};
    if (choice.within) break;
  }
  return choice;
}

}  // namespace fftune
