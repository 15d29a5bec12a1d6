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
#include <cstdint>
#include <optional>
#include <vector>

#include "core/lti/state_space.h"
#include "core/signal/signal.h"

namespace fftune {

struct NoilcWeights {
  double we = 1.0;   ///< error weight (> 0)
  double wu = 0.0;   ///< input weight (≥ 0)
  double wdu = 0.0;  ///< input-change weight (≥ 0)
};

/// The lifted oracle: builds G̃ (N p × N m) from the Markov parameters and solves
/// min ‖√W_e(G̃Δ − ẽ)‖² + w_u‖u_i + Δ‖² + w_du‖Δ‖² (the minimizer of the normal equations
/// (G̃ᵀW_eG̃ + W_u + W_du) Δ = G̃ᵀW_e ẽ − W_u u_i of eq. 9) as one stacked least squares by a
/// complete orthogonal decomposition — not the normal equations, whose condition number is the
/// square (‖G‖²_∞/w_u ≈ 10¹² at the weights compare chooses). With w_u = w_du = 0 it returns the
/// minimum-norm solution; for a non-minimum-phase G̃ that problem itself is ill-conditioned
/// (|z_nmp|^N), and neither this nor the Riccati form is meaningful there. O((N m)³); short trials.
/// @throws InvalidArgument on dimension mismatch, non-positive w_e, negative w_u/w_du,
///         ("signal") for N m > 4000.
Signal noilc_update_lifted(const StateSpace& process, const Signal& u_i, const Signal& e_i, const NoilcWeights& w);

/// The same update by dynamic programming: the Riccati recursion backwards (stopped once it
/// has converged to machine precision, after which the gains are constant), then one forward
/// pass. @throws InvalidArgument as above (no length limit).
///
/// With W_u = W_du = 0 the problem is the exact inverse of the lifted process over the trial:
/// the last weighted samples are reached only through the first Markov parameter of SP, so the
/// input there grows without bound (330 V at the end of a 2 µm triangle on feng-piezo, whose
/// amplifier gives ±5 V), and for a non-minimum-phase SP the lifted inverse grows like |z_nmp|^N.
/// Any W_u > 0 bounds it; noilc_weights_within() chooses one that keeps the input in range.
Signal noilc_update(const StateSpace& process, const Signal& u_i, const Signal& e_i, const NoilcWeights& w);

/// ‖G‖_∞ = max_ω σ̄(G(e^{jω})) on 4096 frequencies, uniform in ω over (0, π] (the scale of the
/// lifted normal matrix: its largest eigenvalue tends to ‖G‖²_∞ for long trials).
double hinf_norm_on_grid(const StateSpace& process);

/// NOILC weights that keep the feedforward within the actuators' range.
struct NoilcWeightChoice {
  NoilcWeights weights;        ///< `base` with w_u raised as needed
  double relative_wu = 0.0;    ///< w_u / (w_e ‖G‖²_∞)
  double predicted_peak_fraction = 0.0;  ///< max over inputs of max |u_i| / limit_i, predicted
  bool within = false;                   ///< predicted_peak_fraction ≤ margin
};

/// Chooses W_u for seed 003 Theorem 1 so that the feedforward stays within `limit` (per input,
/// symmetric): the smallest w_u > 0 on the grid {base.wu if > 0} ∪ {ρ w_e ‖G‖²_∞ above it,
/// ρ = 10⁻¹², 10⁻¹¹, …, 1} (never 0: W_u = W_du = 0 is the unbounded exact inverse)
/// for which the NOILC iteration on the nominal process, run `iterations` times on each error of
/// `feedback_errors` in turn (the feedforward carried from one to the next, as on a schedule of
/// references: e = e₀ − G u at each change, then e ← e − G Δu), keeps max |u| ≤ margin · limit.
/// The margin leaves the feedback controller its share of the range. A prediction, from the
/// nominal model: the stage may still saturate, and says so (TrialSignals::saturated_samples).
/// If no grid value keeps it in range, the largest is returned with within = false.
///
/// Sensor noise: with `noise` set, each predicted iteration learns from e + S n, n white with the
/// stage's σ per output (seeded: the same draws for every grid value) and S the loop's sensitivity
/// — what the measured error holds. A near-exact inverse learns the noise too, and its input then
/// grows like a random walk of SP⁻¹ S n (on boeren-two-mass, σ = 2 mrad, to kN m within two
/// iterations at ρ = 10⁻¹²); the prediction sees that.
struct NoilcNoise {
  StateSpace sensitivity;    ///< S: sensor noise → measured error (outputs → outputs)
  Eigen::VectorXd std;       ///< σ per output
  std::uint64_t seed = 1;
};
/// @throws InvalidArgument("limit") unless one positive limit per input; ("margin") unless in
///         (0, 1]; ("iterations") unless ≥ 1; ("noise") on a size mismatch; as noilc_update.
NoilcWeightChoice noilc_weights_within(const StateSpace& process, const std::vector<Signal>& feedback_errors,
                                       const Eigen::Ref<const Eigen::VectorXd>& limit, const NoilcWeights& base, int iterations = 5,
                                       double margin = 0.8, const std::optional<NoilcNoise>& noise = std::nullopt);
/// The same with a number of iterations per error (a schedule: so many trials on each reference).
/// @throws InvalidArgument("iterations") unless one count ≥ 1 per error.
NoilcWeightChoice noilc_weights_within(const StateSpace& process, const std::vector<Signal>& feedback_errors,
                                       const Eigen::Ref<const Eigen::VectorXd>& limit, const NoilcWeights& base,
                                       const std::vector<int>& iterations, double margin, const std::optional<NoilcNoise>& noise);

}  // namespace fftune
