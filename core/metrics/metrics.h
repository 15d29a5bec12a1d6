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
/// O(N) whatever W: the window's sums are updated as it slides, as deviations from a centre near
/// the mean with a rounding bound that re-sums the window before its own error passes 2⁻³² of
/// max(|MA|, MSD) (metrics.cc). Agrees with moving_average_direct, which has rounding of its own,
/// to 1e-13 of |MA| + MSD on the test signals (`MovingAverageAndStd.*`, tests/core/metrics).
/// @throws InvalidArgument("window") unless 1 ≤ W.
Signal moving_average(const Signal& e, int window);

/// Moving standard deviation over the same windows, seed 000 eq. 18:
///   MSD[k] = sqrt((1/|w_k|) Σ_{i ∈ w_k} (e[i] − MA[k])²)
/// O(N) like moving_average, and like it free of the cancellation of running sums of e and e²
/// (nanometre errors on metre offsets keep their spread); its own rounding is kept below 2⁻³² of
/// MSD. Agrees with moving_std_two_pass to 1e-9 of MSD plus 1e-15 of |MA| (the two-pass form's
/// rounding of the mean) on the test signals.
/// @throws InvalidArgument("window") unless 1 ≤ W.
Signal moving_std(const Signal& e, int window);

/// moving_average as the definition reads, each window summed on its own: O(N·W). The oracle
/// of moving_average.
Signal moving_average_direct(const Signal& e, int window);
/// moving_std as the definition reads, two passes per window (mean, then the squared
/// deviations from it): O(N·W). The oracle of moving_std.
Signal moving_std_two_pass(const Signal& e, int window);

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
