#pragma once
/// @file
/// Separation of a state-space system into the modes inside and outside a circle — the modal
/// split of seed 002 eq. 10 and the stable/unstable additive decomposition used by seed 003
/// eq. 24 ("stabsep"). One routine serves both.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "core/lti/state_space.h"

namespace fftune {

/// Result of split_by_modulus(): a real similarity x = V x̃ with
///   V^{-1} A V = diag(A_inner, A_outer)
/// where every eigenvalue of A_inner has |λ| ≤ radius + tolerance and every eigenvalue of
/// A_outer has |λ| > radius + tolerance. The tolerance (1e-6 by default) puts modes on the circle
/// — an integrator, computed as 1 ± 1e-15 — deterministically inside, whatever the rounding.
struct ModulusSplit {
  StateSpace inner;   ///< (A_inner, B_inner, C_inner, D) — carries the whole D
  StateSpace outer;   ///< (A_outer, B_outer, C_outer, 0)
  int marginal_modes; ///< eigenvalues with | |λ| − radius | ≤ 1e-6 (counted in inner or outer
                      ///< as their modulus says; reported because they decay slowly or not at all)
  double condition;   ///< condition number of V (large when the two spectra nearly touch)
};

/// Splits sys into inner + outer (their parallel connection equals sys exactly, up to rounding).
///
/// Method: complex Schur form of A, reordered by Givens swaps (as LAPACK ztrexc) so that the
/// selected eigenvalues lead; an orthonormal real basis of each invariant subspace (they are real
/// because the selections are closed under conjugation); V = [W_inner W_outer]. No eigenvectors
/// are formed, so Jordan blocks (a double integrator) are handled.
/// @param radius the circle, > 0 (1 for discrete-time stability).
/// @throws InvalidArgument("radius") unless radius > 0; NumericalFailure if the Schur iteration
///         fails or the subspaces are numerically dependent (V singular).
ModulusSplit split_by_modulus(const StateSpace& sys, double radius = 1.0, double tolerance = 1e-6);

/// Orthonormal real basis (n × k) of the invariant subspace of A for its eigenvalues with
/// |λ| ≤ radius (inner = true) or |λ| > radius (inner = false).
/// (split_by_modulus passes radius + tolerance.)
Eigen::MatrixXd invariant_subspace_by_modulus(const Eigen::Ref<const Eigen::MatrixXd>& A, double radius, bool inner);

/// Chooses modes: receives the eigenvalues of A (the diagonal of its complex Schur form) and
/// returns one flag per eigenvalue, in that order. The choice must be closed under conjugation
/// (both members of a pair flagged alike) and should keep clusters (the numerical images of a
/// multiple eigenvalue) together, or the two subspaces nearly touch.
using ModeSelection = std::function<std::vector<char>(const Eigen::VectorXcd& eigenvalues)>;

/// Orthonormal real basis (n × k) of the invariant subspace of A for the eigenvalues `select`
/// flags, from one complex Schur form of A reordered by Givens swaps (as split_by_modulus).
/// When B lies in it, the orthogonal projection onto it removes the other modes exactly (they
/// cannot be reached from the input).
/// @throws NumericalFailure if the Schur iteration fails or the flagged eigenvalues are not
///         closed under conjugation (the subspace would not be real).
Eigen::MatrixXd invariant_subspace(const Eigen::Ref<const Eigen::MatrixXd>& A, const ModeSelection& select);

}  // namespace fftune
