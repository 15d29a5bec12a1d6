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

/// W(k, f) = (1/π) Σ_{τ=−N_W}^{N_W} e(k−τ) e(k+τ) e^{−i 2ωτ} for one channel (samples outside the
/// trial are zero). Real (the lag product is symmetric in τ). Computed per k with one FFT of
/// length M = the next power of two ≥ 2 N_W + 1: bin m is ω = π m / M, i.e. f = m / (2 M T),
/// covering 0 … Nyquist. Cost O(N · M log M).
struct WignerVille {
  Eigen::VectorXd times_s;        ///< N
  Eigen::VectorXd frequencies_hz; ///< M bins, 0 … Nyquist
  Eigen::MatrixXd values;         ///< M × N (rows: frequency, cols: time), units signal²
};

/// @throws InvalidArgument("window") unless 1 ≤ N_W ≤ 4096 and 2 N_W + 1 ≤ N;
///         ("channel") if out of range.
WignerVille wigner_ville(const Signal& e, int window, Eigen::Index channel = 0);

/// A detected α-segment.
struct DetectedSegment {
  double time_s;              ///< where the high-frequency energy peaks
  double start_s, end_s;      ///< extent in time
  double frequency_hz;        ///< the highest frequency that holds energy in the segment
  std::vector<int> channels;  ///< channels (axes) in which it was found
};

/// Detection rule, stated so that it can be checked:
///  1. per channel and time k, the high-band energy E(k) = Σ_{f > Ω_LTI} max(W(k, f), 0) Δf;
///  2. a threshold θ = median(E) + `mad_factor` · 1.4826 · MAD(E), and at least
///     `min_fraction` · max(E);
///  3. runs of k with E(k) > θ, joined when less than `merge_gap_s` apart, form segments; each is
///     reported at the k of its largest E(k);
///  4. its frequency is the highest f > Ω_LTI at which W(k_peak, f) exceeds `frequency_fraction`
///     of that column's largest value above Ω_LTI;
///  5. segments of different channels that overlap in time (within merge_gap_s) are merged —
///     the system is coupled, so bandwidth must rise on all inputs together (seed 002 sec. V-B).
struct SegmentDetection {
  double lti_bandwidth_hz;
  double mad_factor = 8.0;
  double min_fraction = 0.1;
  double merge_gap_s = 0.003;
  double frequency_fraction = 0.1;
};

/// Detects α-segments in every channel of e. @throws as wigner_ville; InvalidArgument
/// ("lti_bandwidth_hz") unless 0 < Ω < Nyquist.
std::vector<DetectedSegment> detect_alpha_segments(const Signal& e, int window, const SegmentDetection& rule);

}  // namespace fftune
