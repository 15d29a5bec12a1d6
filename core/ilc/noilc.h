#pragma once
/// @file
/// Norm-optimal ILC, seed 003 Theorem 1:
///   u_{i+1} = argmin_u  J = ‖e_{i+1}‖²_{W_e} + ‖u‖²_{W_u} + ‖u − u_i‖²_{W_du},
///   e_{i+1} = e_i − SP (u − u_i)   (seed 003 eq. 6),
/// with W_e = w_e I, W_u = w_u I, W_du = w_du I. Two implementations of the same quadratic
/// problem: the lifted N × N solve (seed 003 eq. 9; the test oracle, O(N³) time, O(N²) memory)
/// and a finite-horizon Riccati recursion (O(N n³) time, O(N n m) memory) — equal to ~1e-12.
///
/// Alignment (seed 003 eq. 1): with SP of relative degree r, u[k] first shows in e[k + r]; the
/// error is taken as ẽ[k] = e[k + r] and its last r samples, which no input of the trial can
/// reach, carry no weight. Assumptions: SP discrete, stable, its relative degree the same for
/// every output (else the smallest is used); u_i and e_i of equal length N.
///
/// Input-weight floor: w_u is taken as max(w_u, 1e-12 · w_e · Σ_k ‖h_k‖²), h_k the aligned
/// Markov parameters over 2n + 3 samples. With w_u = 0 the optimum is the lifted inverse of the
/// process, which for a zero z_u outside the unit circle grows as |z_u|^N — for the zero at
/// z ≈ 100 that ZOH makes of a 3rd-order Padé delay of 1.03 T, the first update reached 6.6 m
/// and the second 4e10 m; with the floor the same loop learns 2.8e-5 → 2.4e-13 m in one
/// iteration. The floor bounds the condition of the quadratic problem by about 10¹²; on the
/// dai-double-mass S G the update with w_u = 0 still inverts the process to 1e-12
/// (noilc_test.cc). Both implementations apply it.

#include <Eigen/Core>

#include "core/lti/state_space.h"
#include "core/signal/signal.h"

namespace fftune {

struct NoilcWeights {
  double we = 1.0;   ///< error weight (> 0)
  double wu = 0.0;   ///< input weight (≥ 0)
  double wdu = 0.0;  ///< input-change weight (≥ 0)
};

/// The lifted oracle: builds G̃ (N p × N m) from the Markov parameters and solves the normal
/// equations (G̃ᵀW_eG̃ + W_u + W_du) Δ = G̃ᵀW_e ẽ − W_u u_i by LDLᵀ. Use only for short trials.
/// @throws InvalidArgument on dimension mismatch, non-positive w_e, negative w_u/w_du,
///         ("signal") for N > 20000 (the lifted form would need gigabytes).
Signal noilc_update_lifted(const StateSpace& process, const Signal& u_i, const Signal& e_i, const NoilcWeights& w);

/// The same update by dynamic programming: the Riccati recursion backwards (stopped once it
/// has converged to machine precision, after which the gains are constant), then one forward
/// pass. @throws InvalidArgument as above (no length limit).
Signal noilc_update(const StateSpace& process, const Signal& u_i, const Signal& e_i, const NoilcWeights& w);

}  // namespace fftune
