#pragma once
/// @file
/// Pure sample delays of discrete systems, kept as structure. z^{-k} is a chain of k shift
/// states, x₁[t+1] = u[t], x_{i+1}[t+1] = x_i[t], y[t] = x_k[t]: a k-fold eigenvalue at z = 0 in
/// one Jordan block. Numerically its eigenvalues scatter on a circle of radius about ε^{1/k}
/// (0.45 for k = 50) and a Krylov basis of it loses states to rank decisions, so a delay is found
/// and removed here exactly — by zero tests on entries — before any eigen- or Krylov solve.

#include "core/lti/state_space.h"

namespace fftune {

/// z^{-samples} on each of `channels` channels: `samples` shift states per channel, D = 0
/// (a static identity for samples = 0).
/// @throws InvalidArgument("samples") for samples < 0, ("channels") for channels < 1,
///         ("time_base") for a continuous time base.
StateSpace delay_chain(int samples, int channels, TimeBase time_base);

/// A discrete SISO system split as G(z) = z^{-samples} · rest(z).
struct DelayFactor {
  int samples = 0;  ///< delay removed, in samples; ≤ the relative degree of G
  StateSpace rest;  ///< G's realization with `samples` fewer states
};

/// Removes, one at a time, states that are pure shifts of G's input or output:
///  - an input shift p: D = 0, B's only non-zero entry is B_p, row p of A is zero
///    (x_p[t] = B_p u[t−1]); rest keeps the other states with B' = A(:, p) B_p, D' = C_p B_p;
///  - an output shift q: D = 0, C's only non-zero entry is C_q, column q of A is zero
///    (y[t] = C_q x_q[t]); rest has C' = C_q A(q, :), D' = C_q B_q.
/// Exact: rest's entries are products of G's, and rest(z) = z^{samples} G(z). It finds a delay
/// built by series(delay_chain(k, 1, T), G) or series(G, delay_chain(k, 1, T)) and any
/// permutation of its states; a delay mixed into the dynamics by a change of coordinates is
/// not found (samples is then smaller than the delay).
/// @throws InvalidArgument("system") for a MIMO or continuous system.
DelayFactor factor_delay(const StateSpace& siso);

}  // namespace fftune
