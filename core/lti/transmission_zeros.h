#pragma once
/// @file
/// Transmission zeros of square systems.

#include <Eigen/Core>

#include "core/lti/state_space.h"

namespace fftune {

/// Finite transmission zeros of a square system (SISO: the zeros of its transfer function): the
/// finite generalized eigenvalues λ of the Rosenbrock pencil
///   [A − λI  B]
///   [C       D]
/// computed by the real QZ algorithm after scaling B, C, D to the size of A (input and output
/// scaling does not move zeros). Eigenvalues with |β| ≤ 1e-10·|α| count as infinite.
/// For a non-minimal realization, input- and output-decoupling zeros (uncontrollable or
/// unobservable modes) appear as well — use a minimal realization.
/// @throws InvalidArgument("system") if the system is not square.
Eigen::VectorXcd transmission_zeros(const StateSpace& sys);

/// The `count` zeros of smallest magnitude among `computed` (the QZ result of a system known to
/// have `count` finite zeros; the rest are numerically finite images of infinite zeros), closed
/// under conjugation: pairs are kept or dropped whole. Of the conjugate-closed choices of `count`
/// roots (the a smallest real roots and the (count − a)/2 smallest pairs), the one whose sorted
/// magnitudes are lexicographically smallest; cutting a magnitude-sorted list instead can keep
/// half of a pair.
/// Output order as sort_conjugate_pairs.
/// @throws InvalidArgument("count") if count is negative or larger than computed.size();
///         InvalidArgument("zeros") if `computed` is not closed under conjugation (and count > 0:
///         keeping none needs no pairing);
///         NumericalFailure if no conjugate-closed choice exists (e.g. an odd count, no real root).
Eigen::VectorXcd smallest_conjugate_closed(const Eigen::VectorXcd& computed, Eigen::Index count);

}  // namespace fftune
