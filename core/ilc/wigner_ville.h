#pragma once
/// @file
/// Wigner–Ville time-frequency distribution of an error signal (seed 002 sec. V-B) and the
/// automatic detection of α-segments: the times and frequency ranges where the error's energy
/// lies above the LTI learning bandwidth (the analogue of seed 002 Table I, which the paper picks
/// by eye).

#include <Eigen/Core>
#include <vector>

#include "core/signal/signal.h"

namespace fftune {

/// W(k, ω) = (1/π) Σ_{τ=−N_W}^{N_W} z(k+τ) z*(k−τ) e^{−i 2ωτ} for one channel, with z the analytic
/// signal of e (`analytic_signal`) — with `min_frequency_hz` = f₀ > 0, of e's content above f₀
/// only, so that nothing below f₀ enters W, not even through cross terms.
///
/// Outside the trial e is taken as held at its end values for N_W samples and then tapered to zero
/// by a raised cosine over N_W more (the trial starts and ends at rest, as everywhere in fftune):
/// the window is never cut at the ends, and a non-zero end value is no step (a step would put
/// broadband energy at the ends of every trial).
///
/// Seed 002 sec. V-B writes the sum on the real e. For a real signal the lag product
/// e(k−τ) e(k+τ) holds cos(2ω₀τ) for a component at ω₀, and e^{−i2ωτ} cannot tell 2ω₀ from
/// 2π − 2ω₀: the distribution repeats every π in ω, so a component at f appears at f and at
/// fs/2 − f, and the cross term of its positive and negative frequencies at 0 and fs/2. On z
/// (no negative frequencies) the lag product holds e^{i2ω₀τ} only, 2ω₀ ∈ [0, 2π) is unambiguous,
/// and bin m means f = m / (2 M T) over 0 … Nyquist (Cohen, Time-Frequency Analysis, ch. 8:
/// the Wigner distribution is computed on the analytic signal for this reason).
///
/// Cross terms: two components at (t₁, f₁) and (t₂, f₂) less than 2 N_W T apart in time give an
/// oscillating term at ((t₁+t₂)/2, (f₁+f₂)/2); a low-frequency error everywhere and a burst at f₂
/// give one at (f₁+f₂)/2 — the reason detection computes W above Ω_LTI only.
///
/// Real (the lag product is Hermitian in τ). Computed per k with one FFT of length M = the next
/// power of two ≥ 2 N_W + 1. The lag window is rectangular, as in the paper: a stationary tone
/// shows sinc side lobes (−0.22 of the peak) around its frequency; a burst shorter than the
/// window is Gaussian-like in f with no side lobes. Units signal²; Σ_m W(k, ω_m) π/M = |z(k)|²
/// (the frequency marginal). Cost O(N log N + N · M log M).
struct WignerVille {
  Eigen::VectorXd times_s;        ///< N
  Eigen::VectorXd frequencies_hz; ///< M bins, f_m = m / (2 M T), 0 … Nyquist·(M−1)/M
  Eigen::MatrixXd values;         ///< M × N (rows: frequency, cols: time), units signal²
};

/// @throws InvalidArgument("window") unless 1 ≤ N_W ≤ 4096 and 2 N_W + 1 ≤ N;
///         ("channel") if out of range; ("min_frequency_hz") unless 0 ≤ f₀ < Nyquist.
WignerVille wigner_ville(const Signal& e, int window, Eigen::Index channel = 0, double min_frequency_hz = 0.0);

/// A detected α-segment.
struct DetectedSegment {
  double time_s;              ///< where the high-frequency energy peaks
  double start_s, end_s;      ///< extent in time
  double frequency_hz;        ///< the highest frequency that holds energy in the segment (rule 4)
  std::vector<int> channels;  ///< channels (axes) in which it was found
  double peak_frequency_hz = 0.0;  ///< the frequency of the largest W(k_peak, f) above Ω_LTI
  double energy = 0.0;             ///< E(k_peak) of rule 1, after smoothing (signal² · Hz)
};

/// Detection rule, stated so that it can be checked:
///  1. per channel and time k, the high-band energy E(k) = Σ_{f > Ω_LTI} W(k, f) Δf, W computed on
///     the analytic signal of e's content above Ω_LTI (`min_frequency_hz`): E holds neither
///     mirrored low-band energy nor cross terms of the low band with the high band. Signed: by the
///     marginal property it is the instantaneous power of that content (a sum of max(W, 0) would
///     rectify the lag window's noise products, which grow with √N_W). Then a centred moving
///     average over `smoothing_samples` (an error spike at a corner lasts several samples, a noise
///     peak one);
///  2. a threshold θ = median(E) + `mad_factor` · 1.4826 · MAD(E), and at least
///     `min_fraction` · max(E);
///  3. runs of k with E(k) > θ, joined when less than `merge_gap_s` apart, form segments; each is
///     reported at the k of its largest E(k);
///  4. its frequency is the highest f > Ω_LTI at which W(k_peak, f) exceeds `frequency_fraction`
///     of that column's largest value above Ω_LTI (for a Gaussian burst of envelope
///     exp(−t²/σ²) at f₀: f₀ + √(2 ln(1/fraction)) / (2πσ)); the peak frequency is where that
///     largest value is;
///  5. segments of different channels that overlap in time (within merge_gap_s) are merged —
///     the system is coupled, so bandwidth must rise on all inputs together (seed 002 sec. V-B);
///     the merged one has the highest top frequency, the peak frequency and energy of its most
///     energetic part, and the mean of the parts' peak times.
struct SegmentDetection {
  double lti_bandwidth_hz;
  double mad_factor = 6.0;
  double min_fraction = 0.1;
  double merge_gap_s = 0.003;
  double frequency_fraction = 0.1;
  int smoothing_samples = 3;
};

/// Detects α-segments in every channel of e. @throws as wigner_ville; InvalidArgument
/// ("lti_bandwidth_hz") unless 0 < Ω < Nyquist; ("smoothing_samples") unless ≥ 1.
std::vector<DetectedSegment> detect_alpha_segments(const Signal& e, int window, const SegmentDetection& rule);

}  // namespace fftune
