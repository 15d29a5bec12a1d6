#pragma once
/// @file
/// Tracking-error metrics: RMS, max |e|, two-norm (DESIGN.md "trial metrics"), moving average
/// and moving standard deviation (seed 000 eq. 17–18), the cumulative power spectrum
/// (seed 001 Fig. 8), and settling time to a band.

#include <Eigen/Core>

#include "core/signal/signal.h"

namespace fftune {

/// Per channel: rms = sqrt(Σ e²/N), max = max |e|, two_norm = sqrt(Σ e²), computed without
/// intermediate overflow or underflow (errors of 1e-300 or 1e200 give their true values).
/// For finite e, rms and max are finite; two_norm is +inf only if sqrt(Σ e²) > DBL_MAX.
struct ErrorMetrics {
  Eigen::VectorXd rms;
  Eigen::VectorXd max_abs;
  Eigen::VectorXd two_norm;
};

/// @throws InvalidArgument("signal") for an empty signal.
ErrorMetrics error_metrics(const Signal& e);

/// Moving average over a centred window of W samples, seed 000 eq. 17:
///   MA[k] = (1/|w_k|) Σ_{i ∈ w_k} e[i],  w_k = [k − ⌊W/2⌋, k − ⌊W/2⌋ + W − 1] ∩ [0, N),
/// i.e. exactly W samples away from the ends (the paper's sum from k − N/2 to k + N/2 has W + 1
/// terms over a divisor W; we use W terms), truncated and renormalized at the ends.
/// @throws InvalidArgument("window") unless 1 ≤ W.
Signal moving_average(const Signal& e, int window);

/// Moving standard deviation over the same windows, seed 000 eq. 18:
///   MSD[k] = sqrt((1/|w_k|) Σ_{i ∈ w_k} (e[i] − MA[k])²)
/// computed in two passes per window (no cancellation at nanometre errors on metre offsets).
Signal moving_std(const Signal& e, int window);

/// One-sided cumulative power spectrum of each channel: C(f_k) = Σ_{j ≤ k} P_j with P_j the
/// periodogram power at f_j = j/(N T), j = 0 … ⌊N/2⌋, normalized so that C at the Nyquist
/// frequency equals the mean square Σ e²/N (Parseval). Units: signal².
struct CumulativeSpectrum {
  Eigen::VectorXd frequencies_hz;
  Eigen::MatrixXd cumulative;  ///< (⌊N/2⌋ + 1) × channels
};
/// @throws InvalidArgument("signal") for fewer than 2 samples.
CumulativeSpectrum cumulative_power_spectrum(const Signal& e);

/// Settling time of each channel to the band |e| ≤ band, counted from sample `from`: the time
/// from `from` to the first sample after which |e| stays within the band. 0 if it never leaves
/// the band after `from`; +inf if it is still outside at the last sample.
/// @throws InvalidArgument("band") unless band > 0; ("from") if outside [0, N).
Eigen::VectorXd settling_time_s(const Signal& e, double band, Eigen::Index from);

}  // namespace fftune
