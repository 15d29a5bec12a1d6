#pragma once
/// @file
/// Interconnections of state-space systems (SISO and MIMO). All operands must share one time
/// base and have compatible dimensions.

#include <Eigen/Core>
#include <vector>

#include "core/lti/state_space.h"

namespace fftune {

/// Series connection: u → first → second → y, i.e. G = second · first.
/// State order [x_first; x_second].
/// @throws InvalidArgument("second") if second.inputs() != first.outputs() or time bases differ.
StateSpace series(const StateSpace& first, const StateSpace& second);

/// Parallel connection G = a + b (same input, outputs summed). State order [x_a; x_b].
/// @throws InvalidArgument("b") on dimension or time-base mismatch.
StateSpace parallel(const StateSpace& a, const StateSpace& b);

/// Negative feedback: y = G u₁, u₁ = u − K y, closed loop u → y = G (I + K G)^{-1}.
/// State order [x_G; x_K]. Direct feedthrough in both is allowed when I + D_G D_K is invertible.
/// @param sign −1 for negative (default), +1 for positive feedback.
/// @throws InvalidArgument("feedback") if the loop is algebraically ill-posed
///         (I − sign·D_G D_K singular) or on dimension mismatch.
StateSpace feedback(const StateSpace& plant, const StateSpace& controller, int sign = -1);

/// Block-diagonal stacking: inputs and outputs of the systems side by side.
StateSpace append(const std::vector<StateSpace>& systems);

/// Similarity transformation x = T x̃: (T^{-1} A T, T^{-1} B, C T, D).
/// @throws InvalidArgument("T") if T is not square of the state dimension or is singular.
StateSpace similarity_transform(const StateSpace& sys, const Eigen::Ref<const Eigen::MatrixXd>& T);

/// Sensitivity functions of the loop of DESIGN.md (feedback K on plant G, error e = r − y):
/// loop L = G K, sensitivity S = (I + G K)^{-1}, complementary sensitivity T = (I + G K)^{-1} G K,
/// process sensitivity S G = (I + G K)^{-1} G (r... from an input disturbance to y).
struct LoopSystems {
  StateSpace loop;                  ///< L = G K  (controller first)
  StateSpace sensitivity;           ///< S, e per unit r
  StateSpace complementary;         ///< T, y per unit r
  StateSpace process_sensitivity;   ///< S G, y per unit input disturbance (parallel feedforward)
};
/// @throws InvalidArgument on dimension mismatch or an ill-posed loop.
LoopSystems loop_systems(const StateSpace& plant, const StateSpace& controller);

}  // namespace fftune
