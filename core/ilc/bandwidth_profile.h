#pragma once
/// @file
/// The parametrized bandwidth profile Ω(k) of a time-varying Q-filter (seed 002 sec. V-C,
/// Fig. 13): Ω_β on the β-segments, Ω_α,i for N_α,i samples centred at each α-segment time T_i,
/// low-pass smoothed "so that the bandwidth transitions gradually" (sec. VI-C).

#include <Eigen/Core>
#include <vector>

namespace fftune {

struct AlphaSegment {
  double time_s;        ///< centre T_i
  double bandwidth_hz;  ///< Ω_α,i
  int width_samples;    ///< N_α,i ≥ 1
};

struct BandwidthProfileSpec {
  double beta_hz;                      ///< Ω_β
  std::vector<AlphaSegment> segments;
  int smoothing_samples = 0;           ///< centred moving average of this many samples (0 or 1: none)
};

/// Ω(k), k = 0 … N−1: Ω_β, raised to max(Ω_β, Ω_α,i) on |k − T_i/T| ≤ (N_α,i − 1)/2, then the
/// centred moving average of `smoothing_samples` (renormalized at the ends): piecewise linear
/// ramps of that length, no jumps.
/// @throws InvalidArgument("beta_hz" | "segments[i].…" | "smoothing_samples") for values ≤ 0,
///         above the Nyquist frequency, or outside the trial.
Eigen::VectorXd bandwidth_profile(const BandwidthProfileSpec& spec, Eigen::Index length, double sample_time_s);

}  // namespace fftune
