#include "core/ff/mdi.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "core/common/checks.h"
#include "core/ff/least_squares.h"
#include "core/ff/loop_inverse.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"
#include "core/lti/transfer_function.h"
#include "core/signal/filter.h"

namespace fftune {

namespace {

// z^{-(j)} applied to a signal: a delay by j samples.
Eigen::VectorXd delayed(const Eigen::VectorXd& x, int j) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(x.size());
  if (j < x.size()) out.tail(x.size() - j) = x.head(x.size() - j);
  return out;
}

StateSpace fir_system(const Eigen::VectorXd& taps, double T) {
  if (taps.cwiseAbs().maxCoeff() == 0.0) return StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), TimeBase::discrete(T));
  // Σ_j θ_j z^{-(j−1)} = (θ_1 z^{n−1} + … + θ_n) / z^{n−1}.
  Eigen::VectorXd den = Eigen::VectorXd::Zero(taps.size());
  den(0) = 1.0;
  return to_state_space(TransferFunction::discrete(taps, den, T));
}

struct TaskData {
  Eigen::VectorXd r, y, e, theta;
  double T;
};

TaskData check_task(const MdiController& current, const Signal& r, const Signal& y, const Signal& e, const MdiSettings& s) {
  validate(s);
  const double T = current.model.g0.time_base().sample_time_s();
  for (const auto& [sig, name] : {std::pair{&r, "r"}, std::pair{&y, "y"}, std::pair{&e, "e"}}) {
    FFTUNE_CHECK_ARG(sig->channels() == 1, name, "MDI-ILC is SISO: one channel expected");
    require_sample_time(*sig, T, name);
  }
  require_compatible(r, y, "y");
  require_compatible(r, e, "e");
  FFTUNE_CHECK_ARG(r.length() > 2 * s.taps, "r", "the task is too short for " + std::to_string(s.taps) + " taps");
  Eigen::VectorXd theta = current.theta.size() == 0 ? Eigen::VectorXd::Zero(s.taps) : current.theta;
  FFTUNE_CHECK_ARG(theta.size() == s.taps, "theta",
                   "the controller has " + std::to_string(theta.size()) + " taps, the settings " + std::to_string(s.taps));
  require_finite(theta, "theta");
  return {r.channel(0), y.channel(0), e.channel(0), theta, T};
}

// The stacked least squares of J:  [√w_e P; √w_u U; √w_du U] θ ≈ [√w_e p; 0; √w_du U θ_i].
MdiUpdate solve_cost(const Eigen::MatrixXd& P, const Eigen::VectorXd& p, const Eigen::MatrixXd& U, const Eigen::VectorXd& theta_i,
                     const MdiSettings& s) {
  const Eigen::Index n = P.cols(), m = P.rows();
  const Eigen::Index N = U.rows();
  Eigen::Index rows = m + (s.wu > 0 ? N : 0) + (s.wdu > 0 ? N : 0);
  Eigen::MatrixXd A(rows, n);
  Eigen::VectorXd b(rows);
  Eigen::Index at = 0;
  A.topRows(m) = std::sqrt(s.we) * P;
  b.head(m) = std::sqrt(s.we) * p;
  at = m;
  if (s.wu > 0) {
    A.middleRows(at, N) = std::sqrt(s.wu) * U;
    b.segment(at, N).setZero();
    at += N;
  }
  if (s.wdu > 0) {
    A.middleRows(at, N) = std::sqrt(s.wdu) * U;
    b.segment(at, N) = std::sqrt(s.wdu) * (U * theta_i);
  }
  std::vector<std::string> names;
  for (Eigen::Index j = 1; j <= n; ++j) names.push_back("theta_" + std::to_string(j));
  const LeastSquaresFit fit = least_squares(A, b, names, "reference");
  return {fit.coefficients, fit.condition_number};
}

// Impulse response h[0 … N−1] of num/den (descending powers) by power-series division.
Eigen::VectorXd impulse_response(const TransferFunction& tf, Eigen::Index N) {
  const Eigen::Index n = tf.den().size() - 1;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 1);
  b.tail(tf.num().size()) = tf.num();
  const Eigen::VectorXd& a = tf.den();
  Eigen::VectorXd h = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 0; k < N; ++k) {
    double acc = k <= n ? b(k) : 0.0;
    for (Eigen::Index i = 1; i <= std::min(k, n); ++i) acc -= a(i) * h(k - i);
    h(k) = acc / a(0);
  }
  return h;
}

Eigen::MatrixXd toeplitz(const Eigen::VectorXd& h) {
  const Eigen::Index N = h.size();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N);
  for (Eigen::Index j = 0; j < N; ++j) M.col(j).tail(N - j) = h.head(N - j);
  return M;
}

}  // namespace

std::string to_string(MdiStructure structure) { return structure == MdiStructure::kLiteral ? "literal" : "shifted"; }

MdiStructure mdi_structure_from_string(const std::string& name) {
  if (name == "literal") return MdiStructure::kLiteral;
  if (name == "shifted") return MdiStructure::kShifted;
  throw InvalidArgument("structure", "expected literal or shifted, got '" + name + "'");
}

MdiModelPart mdi_model_part(const StateSpace& nominal_plant, double radius, MdiStructure structure) {
  FFTUNE_CHECK_ARG(nominal_plant.is_siso(), "plant", "MDI-ILC is SISO (seed 003)");
  FFTUNE_CHECK_ARG(nominal_plant.states() >= 1, "plant", "the plant has no poles: C_mb = A/(z^d B_s) is undefined");
  const CancellableInverse inv = cancellable_inverse(nominal_plant, radius);
  // k G_c = A/(z^{r+n_u} B_s), and deg A − deg B_s = r + n_u: the shifted G₀. The literal one is
  // one sample later.
  const StateSpace& Gc = inv.causal;
  StateSpace g0(Gc.A(), Gc.B(), inv.plant_gain * Gc.C(), inv.plant_gain * Gc.D(), Gc.time_base());
  const int excess = inv.relative_degree + static_cast<int>(inv.uncancelled_zeros.size());
  const int d = structure == MdiStructure::kLiteral ? excess : excess - 1;
  FFTUNE_CHECK_ARG(d >= 0, "structure",
                   "the shifted structure needs deg A > deg B_s (C_mb = A/(z^d B_s) with d = " + std::to_string(excess) + " − 1 < 0)");
  if (structure == MdiStructure::kLiteral) g0 = series(g0, delay_chain(1, 1, Gc.time_base()));
  Zpk shown = Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd(0), 1.0, Gc.time_base());
  try {
    shown = factored_form(g0).zpk;
  } catch (const NumericalFailure&) {  // the display form only
  }
  return MdiModelPart{std::move(shown), d, inv.uncancelled_zeros, inv.plant_gain, std::move(g0)};
}

StateSpace MdiModelPart::g0_system() const { return realization ? *realization : to_state_space(g0); }

Signal MdiController::feedforward(const Signal& reference) const {
  require_sample_time(reference, model.g0.time_base().sample_time_s(), "reference");
  FFTUNE_CHECK_ARG(reference.channels() == 1, "reference", "MDI feedforward is SISO");
  return filter_causal(system(), reference);
}

StateSpace MdiController::system() const {
  const double T = model.g0.time_base().sample_time_s();
  return series(model.g0_system(), fir_system(theta, T));
}

Eigen::VectorXcd MdiController::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  const double T = model.g0.time_base().sample_time_s();
  Eigen::VectorXcd h = model.realization ? model.realization->frequency_response_siso(frequencies_hz) : model.g0.frequency_response(frequencies_hz);
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    std::complex<double> fir = 0.0;
    for (Eigen::Index j = 0; j < theta.size(); ++j)
      fir += theta(j) * std::polar(1.0, -2.0 * M_PI * frequencies_hz(i) * T * static_cast<double>(j));
    h(i) *= fir;
  }
  return h;
}

void validate(const MdiSettings& s) {
  FFTUNE_CHECK_ARG(s.taps >= 1 && s.taps <= 64, "taps", "must be 1…64, got " + std::to_string(s.taps));
  FFTUNE_CHECK_ARG(std::isfinite(s.we) && s.we > 0.0, "we", "must be > 0");
  FFTUNE_CHECK_ARG(std::isfinite(s.wu) && s.wu >= 0.0, "wu", "must be ≥ 0");
  FFTUNE_CHECK_ARG(std::isfinite(s.wdu) && s.wdu >= 0.0, "wdu", "must be ≥ 0");
}

MdiUpdate mdi_update(const StateSpace& feedback, const MdiController& current, const Signal& r, const Signal& y, const Signal& e,
                     const MdiSettings& settings) {
  const TaskData d = check_task(current, r, y, e, settings);
  MdiController now = current;
  now.theta = d.theta;
  const Eigen::Index N = d.r.size();
  const int n = settings.taps;
  const StateSpace g0 = current.model.g0_system();
  const LoopInverse inverse = apply_loop_inverse(feedback, now.system(), y);
  const Eigen::VectorXd gw = filter_causal(g0, inverse.signal).channel(0);
  const Eigen::VectorXd gr = filter_causal(g0, r).channel(0);
  Eigen::MatrixXd R(N, n), U(N, n), Z(N, n);
  for (int j = 1; j <= n; ++j) {
    R.col(j - 1) = delayed(gw, j - 1);
    U.col(j - 1) = delayed(gr, j - 1);
    Z.col(j - 1) = delayed(d.r, j);
  }
  // The predicted error uses the rows where w is exact (R is a causal filter of w).
  const Eigen::Index V = inverse.valid_samples;
  FFTUNE_CHECK_ARG(V > 2 * n, "r", "the task is too short for " + std::to_string(n) + " taps");
  const auto Rv = R.topRows(V);
  const Eigen::VectorXd target = d.e.head(V) + Rv * d.theta;
  if (settings.estimator == BasisEstimator::kLeastSquares) return solve_cost(Rv, target, U, d.theta, settings);
  // Orthonormal basis of the instrument space: ‖Z̃ᵀ x‖ = ‖Q_zᵀ x‖.
  Eigen::HouseholderQR<Eigen::MatrixXd> qz(Z.topRows(V));
  const Eigen::MatrixXd Qz = qz.householderQ() * Eigen::MatrixXd::Identity(V, n);
  const Eigen::MatrixXd P = Qz.transpose() * Rv;
  const Eigen::VectorXd p = Qz.transpose() * target;
  return solve_cost(P, p, U, d.theta, settings);
}

MdiUpdate mdi_update_lifted(const StateSpace& feedback, const MdiController& current, const Signal& r, const Signal& y,
                            const Signal& e, const MdiSettings& settings) {
  const TaskData d = check_task(current, r, y, e, settings);
  const Eigen::Index N = d.r.size();
  FFTUNE_CHECK_ARG(N <= 3000, "r", "the lifted oracle is limited to 3000 samples");
  const int n = settings.taps;
  MdiController now = current;
  now.theta = d.theta;
  const Eigen::MatrixXd Gmb = toeplitz(impulse_response(to_transfer_function(current.model.g0_system()), N));
  const Eigen::VectorXd h_C = impulse_response(to_transfer_function(feedback), N) +
                              impulse_response(to_transfer_function(now.system()), N);
  FFTUNE_CHECK_ARG(std::abs(h_C(0)) > 0.0, "feedback", "the lifted oracle needs a biproper C_fb + C_ff");
  const Eigen::MatrixXd Cinv = toeplitz(h_C).triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(N, N));
  auto shift = [N](int j) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(N, N);
    for (Eigen::Index k = j; k < N; ++k) S(k, k - j) = 1.0;
    return S;
  };
  Eigen::MatrixXd R(N, n), U(N, n), Z(N, n);
  const Eigen::VectorXd w = Cinv * d.y;
  for (int j = 1; j <= n; ++j) {
    R.col(j - 1) = Gmb * (shift(j - 1) * w);
    U.col(j - 1) = Gmb * (shift(j - 1) * d.r);
    Z.col(j - 1) = shift(j) * d.r;
  }
  // IV: P = Z̃ᵀR with Z̃ = Z (ZᵀZ)^{-1/2} by the symmetric eigen-decomposition; LS: P = R.
  Eigen::MatrixXd Zt = Eigen::MatrixXd::Identity(N, N);
  if (settings.estimator == BasisEstimator::kInstrumentalVariable) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Z.transpose() * Z);
    Zt = Z * eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  }
  const Eigen::MatrixXd P = Zt.transpose() * R;
  const Eigen::MatrixXd UtU = U.transpose() * U;
  const Eigen::MatrixXd H = settings.we * P.transpose() * P + (settings.wu + settings.wdu) * UtU;
  const Eigen::VectorXd rhs = settings.we * P.transpose() * (Zt.transpose() * (d.e + R * d.theta)) + settings.wdu * UtU * d.theta;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  MdiUpdate out;
  out.theta_next = ldlt.solve(rhs);
  const Eigen::VectorXd sd = H.diagonal().cwiseSqrt().cwiseInverse();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(sd.asDiagonal() * H * sd.asDiagonal());
  out.condition_number = std::sqrt(svd.singularValues()(0) / svd.singularValues()(n - 1));
  return out;
}

}  // namespace fftune
