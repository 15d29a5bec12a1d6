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

struct IvUpdate {
  Eigen::VectorXd theta_delta;   ///< θ^Δ
  Eigen::VectorXd theta_next;    ///< θ_{j+1}
  LeastSquaresFit fit;           ///< of the last solve (standard errors, condition number)
  int bootstrap_iterations = 0;  ///< solves done (1 for least squares)
  bool bootstrap_converged = false;
  std::vector<Eigen::VectorXd> bootstrap_history;  ///< θ^Δ after each solve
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
