#pragma once
/// @file
/// Iterative feedforward tuning with instrumental variables, seed 001 Procedure 1 (sec. 3):
/// after task j with parameters θ_j of C_ff = Ψ θ (basis of seed 001 eq. 6, kBackwardDifference),
///   Φ_j = Ψ (C_fb + C_ff^j)^{-1} y_j                           (eq. 15)
///   bootstrap i = 1 … M:  C_ff,<i> = Ψ(θ_j + θ^Δ_<i>)  (θ^Δ_<1> = 0)
///                         Z_<i> = Ψ (C_fb + C_ff,<i>)^{-1} r   (eq. 19)
///                         θ^Δ_<i+1> = (Z_<i>ᵀ Φ_j)^{-1} Z_<i>ᵀ e_j   (eq. 17)
///   θ_{j+1} = θ_j + θ^Δ                                        (eq. 8)
/// The instruments are built from the known reference only, so they are uncorrelated with the
/// measurement noise and the estimate is unbiased; the plain least-squares estimate
/// θ^Δ = argmin ‖e_j − Φ_j θ‖ regresses on the noisy Φ_j and is biased (seed 001 sec. 3.3) — it
/// is offered beside it for comparison.
///
/// Assumptions: SISO, parallel feedforward (u = C_fb e + C_ff r); r, y, e of one task, equal
/// length and sample time, the system at rest before k = 0.
///
/// Uncertainty. The regression residual ε = e_j − Φ_j θ^Δ is not white: with y = y° + S v (white
/// sensor noise v of variance σ² seen through the loop) it is ε = r − (C_fb + C_ff^{j+1})
/// (C_fb + C_ff^j)^{-1} y, whose noise part is −(C_fb + C_ff^{j+1})(C_fb + C_ff^j)^{-1} S v; where
/// the basis holds P^{-1} (the IV's own hypothesis, under which it is unbiased) and θ_{j+1} is
/// near it, (C_fb + C_ff^{j+1}) S = C_ff^{j+1}, so
///   ε = −H v,   H = C_ff(θ_{j+1}) (C_fb + C_ff^j)^{-1}     — known, no model of P or S.
/// H is a differentiator (ψ_a ~ 4/T², ψ_s ~ 16/T⁴ at Nyquist): ε is dominated by amplified
/// high-frequency noise that the smooth instruments hardly see, and the white-residual formula
/// σ̂²(ZᵀΦ)^{-1}ZᵀZ(ΦᵀZ)^{-1} overstates the spread by orders of magnitude (600× on the
/// mass–damper test loop). The covariance of the IV estimate with coloured noise (Söderström &
/// Stoica, Instrumental Variable Methods for System Identification, the filtered-instrument form) is
///   Cov θ^Δ = σ̂² (ZᵀΦ)^{-1} Z̄ᵀZ̄ (ΦᵀZ)^{-1},   Z̄ = Hᵀ Z,   σ̂² = ‖ε̂‖² / ‖H‖_F²,
/// Hᵀ applied as time-reverse, filter, time-reverse (H is Toeplitz up to the trial's ends), ‖H‖_F²
/// over the fitted rows as V Σ h_k² with h the response to an impulse in mid-trial. Where the
/// residual also holds unmodelled (deterministic) error, σ̂ and so the intervals are conservative;
/// a process disturbance (force noise) instead of sensor noise has another H and is not covered.
#include <Eigen/Core>
#include <string>
#include <vector>
#include "core/ff/basis.h"
#include "core/ff/least_squares.h"
#include "core/lti/state_space.h"
#include "core/signal/signal.h"

namespace fftune {

enum class BasisEstimator { kInstrumentalVariable, kLeastSquares };
std::string to_string(BasisEstimator estimator);

struct IvSettings {
  std::vector<BasisTerm> terms{BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};
  BasisEstimator estimator = BasisEstimator::kInstrumentalVariable;
  int bootstrap_iterations = 10;       ///< M, ≥ 1
  double bootstrap_tolerance = 1e-6;   ///< stop when ‖Δθ^Δ‖ ≤ tol ‖θ^Δ‖
};
/// @throws InvalidArgument("terms" | "bootstrap_iterations" | "bootstrap_tolerance").
void validate(const IvSettings& settings);

/// | field | size | meaning |
/// |-------|------|---------|
/// | theta_delta, theta_next | p | θ^Δ, θ_{j+1} |
/// | covariance | p × p | Cov θ^Δ of the file comment (IV); for least squares diag of the white-residual formula (its bias not included) |
/// | fit.standard_errors | p | √diag(covariance) |
struct IvUpdate {
  Eigen::VectorXd theta_delta;   ///< θ^Δ
  Eigen::VectorXd theta_next;    ///< θ_{j+1}
  LeastSquaresFit fit;           ///< of the last solve (standard errors as `covariance`, condition number)
  Eigen::MatrixXd covariance;
  /// σ̂ of the white sensor noise the residual implies (output unit); NaN for least squares.
  double noise_std = 0.0;
  int bootstrap_iterations = 0;  ///< solves done (1 for least squares)
  bool bootstrap_converged = false;  ///< the last change met bootstrap_tolerance within M
  double bootstrap_change = 0.0;     ///< ‖θ^Δ_<M> − θ^Δ_<M−1>‖ / ‖θ^Δ_<M>‖ of the last solve (0 for one solve)
  /// max_k |θ^Δ_<M>,k − θ^Δ_<M−1>,k| / SE_k: the last change in units of the estimate's own
  /// standard errors (below ~0.1 further solves cannot matter; near 1 the bootstrap wanders
  /// within the noise). 0 for one solve.
  double bootstrap_change_se = 0.0;
  std::vector<Eigen::VectorXd> bootstrap_history;  ///< θ^Δ after each solve
  /// Empty, or why the update deserves a look: the bootstrap stopped at M > 1 without meeting
  /// bootstrap_tolerance (M = 1, the plain IV of eq. 17 with the instruments of θ_j, is no
  /// bootstrap and has no warning).
  std::string warning;
};

/// One update of Procedure 1 from the data of task j.
/// @param theta θ_j, one entry per settings.terms.
/// @param r, y, e the task's reference position, measured output and measured error (1 channel).
/// @throws InvalidArgument("theta" | "r" | "y" | "e") on size/sample-time mismatch;
///         ("reference") when the reference does not excite a basis column (named);
///         as apply_loop_inverse().
IvUpdate iv_update(const StateSpace& feedback, const Eigen::Ref<const Eigen::VectorXd>& theta, const Signal& r, const Signal& y,
                   const Signal& e, const IvSettings& settings);

}  // namespace fftune
