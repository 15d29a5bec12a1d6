#pragma once
/// @file
/// Removal of uncontrollable and unobservable modes (Kalman decomposition by orthogonal
/// projections), e.g. after a transfer-function matrix was realized entry by entry.

#include "core/lti/state_space.h"

namespace fftune {

/// A minimal realization with the same transfer function: first the controllable subspace
/// (orthonormal Krylov basis of [B, AB, A²B, …] with SVD rank decisions), then the observable
/// subspace of that (same on the dual). Rank tolerance: on the balanced realization
/// (conversions.h balance) with A, B and C each scaled to unit norm — the subspaces do not depend
/// on those scalings, so the decision does not depend on the units of the input and output (a
/// 1000 kg mass sampled at 50 µs has ‖B‖ ~ 1e-12) — singular values below tol count as zero.
/// The input-decoupling and output-decoupling zeros of the original (its removed modes) are
/// gone, so transmission zeros and inverses of the result are the system's own.
/// A discrete SISO system's pure delay (lti/delay.h factor_delay) is kept out of the projections:
/// the result is series(delay_chain(k, 1, T), rest) with rest minimal and exact shift states,
/// so its poles at z = 0 stay at 0 (and the O(n³) work is on rest alone).
StateSpace minimal_realization(const StateSpace& sys, double tol = 1e-10);

}  // namespace fftune
