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

}  // namespace fftune
