#pragma once
/// @file
/// The discrete analytic signal z = x + i H{x} (Hilbert transform by FFT), the input of any
/// time-frequency distribution that must tell f from fs/2 − f (seed 002's Wigner–Ville).

#include <Eigen/Core>

namespace fftune {

/// z[k] = x[k] + i H{x}[k], k = 0 … N−1, for a real x that is zero outside k = 0 … N−1; with
/// `min_frequency_cycles_per_sample` = ν₀ > 0, the analytic signal of x's content above ν₀ only
/// (an ideal band edge at f = ν₀ fs).
///
/// Computed by the FFT of x zero-padded to L = the next power of two ≥ 2N: Z[m] = X[m]·h[m] with
/// h = 1 at m = 0 and L/2, 2 for 0 < m < L/2, 0 above (the one-sided spectrum; with ν₀ > 0 also
/// 0 for m/L ≤ ν₀), z = IFFT(Z), truncated back to N samples.
/// Assumptions and what they give: with ν₀ = 0, Re z = x (to rounding); the spectrum of z is zero
/// at negative frequencies, so a component at f ∈ (0, fs/2) appears once, at f. The padding keeps
/// the circular wrap of the Hilbert kernel (2/(πn), n odd) at distances ≥ N; what remains of it
/// is ≈ (2/(πL)) Σ x, a low-frequency error that vanishes for zero-mean x. A band-pass
/// x = a(k) cos(ω₀k + φ) whose envelope's spectrum lies below ω₀ has z = a(k) e^{i(ω₀k + φ)}
/// (Bedrosian). Eigen's unsupported FFT (kissfft), O(L log L).
/// @throws InvalidArgument("x") if x is empty or not finite;
///         ("min_frequency_cycles_per_sample") unless 0 ≤ ν₀ < 0.5.
Eigen::VectorXcd analytic_signal(const Eigen::Ref<const Eigen::VectorXd>& x, double min_frequency_cycles_per_sample = 0.0);

}  // namespace fftune
