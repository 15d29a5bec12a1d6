#pragma once
/// @file
/// Stable inversion of square discrete-time systems applied to whole finite signals
/// (seed 002 sec. IV-A-1, eq. 9–13), SISO and MIMO: the d-step delayed inverse, its split into
/// stable (causal) and unstable (anticausal) modes, and the forward shift that cancels the delay.
/// This is the one stable-inversion routine (DESIGN.md); ILC, IV tuning and MDI-ILC reuse it.

#include <Eigen/Core>

#include "core/lti/state_space.h"
#include "core/signal/signal.h"

namespace fftune {

/// A delayed inverse of a square plant P (p = m channels):
///   ζ = P_inv(θ̃),  θ̃_i[k] = θ_i[k + r_i],
/// where r_i is the relative degree of output i and P_inv is the state-space system
///   A_i = A − B M^{-1} N,  B_i = B M^{-1},  C_i = −M^{-1} N,  D_i = M^{-1},
/// with decoupling matrix M (row i: c_i A^{r_i−1} B, or d_i when r_i = 0) and N (row i: c_i A^{r_i}).
/// For D = 0 and rank(CB) = n this is seed 002's one-step inverse (A − B(CB)^{-1}CA, B(CB)^{-1},
/// −(CB)^{-1}CA, (CB)^{-1}). Then P applied to ζ returns θ: P_inv(z) P(z) = diag(z^{-r_i}).
/// The eigenvalues of A_i are the plant's transmission zeros (plus r − … eigenvalues at 0).
struct DelayedInverse {
  StateSpace filter;             ///< P_inv, driven by the shifted signal θ̃
  Eigen::VectorXi preview_steps; ///< r_i, the forward shift of each plant output channel
};

/// @throws InvalidArgument("plant") if the plant is not discrete or not square, an output never
///         responds, or the decoupling matrix M is singular (rcond < 1e-12): the plant has no
///         inverse of this form (the message names the relative degrees).
DelayedInverse delayed_inverse(const StateSpace& plant);

/// The stable inverse of seed 002 eq. 12: the modes of the delayed inverse with |λ| ≤ 1 run
/// causally from zero initial state, those with |λ| > 1 are replaced by the anticausal
/// equivalent (A_nt = A_us^{-1}, B_nt = A_us^{-1} B_us, C_nt = −C_us A_us^{-1},
/// D_nt = −C_us A_us^{-1} B_us) and run backwards from zero final state. (Seed 002 eq. 11
/// prints −D_nt in the output equation and eq. 12 +D_nt; the derivation gives ζ = C_nt x + D_nt θ,
/// i.e. eq. 12.)
struct StableInverse {
  StateSpace causal;             ///< stable modes plus the whole feedthrough D_i
  StateSpace anticausal;         ///< (A_nt, B_nt, C_nt, D_nt), run by filter_anticausal
  Eigen::VectorXi preview_steps; ///< forward shift per plant output channel (the delay correction)
  int unstable_modes;            ///< modes moved to the anticausal part (non-minimum-phase zeros)
  int marginal_modes;            ///< modes with |λ| within 1e-6 of the unit circle, always kept
                                 ///< causal: bounded but undamped (a zero of P at z = −1), or an
                                 ///< integrator (a zero of P at z = 1, e.g. S G under PI feedback)
};

/// @throws as delayed_inverse(); NumericalFailure if the modal split fails.
StableInverse stable_inverse(const StateSpace& plant);

/// Applies the stable inverse to a whole signal θ (N samples, one channel per plant output;
/// `extension`: signal/signal.h SignalExtension):
///   θ̃ = shift_forward(θ, r),  ζ = causal(θ̃) + anticausal(θ̃)
/// so that P ζ ≈ θ. Assumptions: θ is zero before k = 0, and beyond k = N − 1 as `extension`
/// says; the result is exact for that extension, so P applied causally to ζ (zero initial state)
/// reproduces θ except near the start, where the anticausal part's response before k = 0 is
/// cut off. With kHoldLast, θ = θ_end + δθ with δθ zero beyond the end: the anticausal part of
/// the held constant is its steady state, G_ac(1) θ_end (|eig A_nt| < 1), so a trial that ends
/// at rest at a non-zero value has no end transient; with kZero such a trial would see a step
/// to zero after its end, whose anticausal response reaches back 1/(|λ| − 1) samples for a
/// zero λ of P just outside the unit circle.
/// @throws InvalidArgument("signal") on channel-count or sample-time mismatch.
Signal apply_stable_inverse(const StableInverse& inverse, const Signal& theta,
                            SignalExtension extension = SignalExtension::kZero);

}  // namespace fftune
