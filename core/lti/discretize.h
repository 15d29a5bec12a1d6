#pragma once
/// @file
/// Continuous-time models and their zero-order-hold discretization.

#include "core/lti/state_space.h"
#include "core/lti/transfer_function.h"
#include "core/lti/zpk.h"

namespace fftune {

/// Diagonal Padé approximation of e^{-τ s} of order p (p zeros, p poles):
///   num(s) = Σ_k c_k (−τ s)^k,  den(s) = Σ_k c_k (τ s)^k,  c_k = (2p−k)! p! / ((2p)! k! (p−k)!).
/// Its Taylor series matches e^{-τ s} through s^{2p}. τ = 0 gives the constant 1.
/// @throws InvalidArgument("delay_s") for τ < 0 or non-finite; ("pade_order") unless 1 ≤ p ≤ 10.
TransferFunction pade(double delay_s, int order);

/// Zero-order-hold discretization by the augmented matrix exponential
///   exp([A B; 0 0] T) = [A_d B_d; 0 I],  C_d = C, D_d = D,
/// which needs no inverse of A (rigid-body plants have singular A).
/// @throws InvalidArgument("system") if the system is not continuous; ("sample_time_s") unless T > 0.
StateSpace discretize_zoh(const StateSpace& continuous, double sample_time_s);

/// A continuous SISO transfer function with input delay τ: the delay is replaced by its Padé
/// approximation of the given order (the model in series after it), then discretized by ZOH.
/// @throws as pade() and discretize_zoh(); InvalidArgument("num") for an improper model.
StateSpace discretize_zoh(const TransferFunction& continuous, double sample_time_s, int pade_order = 2);

/// Continuous zpk discretized by ZOH (via its well-conditioned cascade realization).
StateSpace discretize_zoh(const Zpk& continuous, double sample_time_s);

/// Bilinear (Tustin) discretization, G_d(z) = G(α (z − 1)/(z + 1)), with α = 2/T, or — with a
/// prewarp frequency f_w > 0 — α = 2π f_w / tan(π f_w T), so that G_d(e^{j2πf_wT}) = G(j2πf_w)
/// exactly. In state space, with M = (αI − A)^{-1} (one LU of a matrix whose eigenvalues are
/// α − λ_i, well conditioned for the poles of a controller, which lie far from s = α):
///   A_d = M (αI + A),  B_d = √(2α) M B,  C_d = √(2α) C M,  D_d = D + C M B
/// (the symmetric scaling of B_d and C_d keeps them of one size; the transfer function does not
/// depend on it). Poles map s → (α + s)/(α − s): the left half-plane onto the unit disc, s = 0
/// onto z = 1 exactly (integrators stay integrators).
/// @throws InvalidArgument("system") if not continuous or if A has an eigenvalue at s = α (it
///         would map to z = ∞); ("sample_time_s") unless T > 0; ("prewarp_hz") unless
///         0 ≤ f_w < 1/(2T) (the Nyquist frequency).
StateSpace discretize_tustin(const StateSpace& continuous, double sample_time_s, double prewarp_hz = 0.0);

/// Matched pole–zero discretization (Franklin, Powell & Workman, Digital Control of Dynamic
/// Systems, sec. 6.3.3): every pole and finite zero maps as s → e^{sT}; of the r zeros at
/// infinity (r = #poles − #zeros) r − 1 map to z = −1 and one stays at infinity, so the result
/// is strictly proper when G is (a one-sample delay, as a computed control law has); the gain
/// matches G at s = 0, or — with a pole or zero at the origin — at ω₀ = 10⁻³ π/T (the sign
/// that keeps the phases within 90°). SISO only; meant for controllers, whose few poles and
/// zeros are well determined.
/// @throws InvalidArgument("system") if not continuous, not SISO, or improper; ("sample_time_s")
///         unless T > 0; NumericalFailure if its zeros cannot be computed.
StateSpace discretize_matched(const StateSpace& continuous, double sample_time_s);

}  // namespace fftune
