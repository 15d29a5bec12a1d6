#include "core/ilc/bandwidth_profile.h"

#include <cmath>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Eigen::VectorXd bandwidth_profile(const BandwidthProfileSpec& spec, Eigen::Index N, double T) {
  require_positive(T, "sample_time_s");
  FFTUNE_CHECK_ARG(N >= 1, "length", "must be >= 1");
  const double nyquist = 0.5 / T;
  FFTUNE_CHECK_ARG(std::isfinite(spec.beta_hz) && spec.beta_hz > 0 && spec.beta_hz <= nyquist, "beta_hz",
                   "must be in (0, " + format_number(nyquist) + "] Hz (the Nyquist frequency), got " + format_number(spec.beta_hz));
  FFTUNE_CHECK_ARG(spec.smoothing_samples >= 0 && spec.smoothing_samples <= 100000, "smoothing_samples", "must be 0 … 100000");
  Eigen::VectorXd omega = Eigen::VectorXd::Constant(N, spec.beta_hz);
  for (std::size_t i = 0; i < spec.segments.size(); ++i) {
    const AlphaSegment& s = spec.segments[i];
    const std::string p = "segments[" + std::to_string(i) + "]";
    FFTUNE_CHECK_ARG(std::isfinite(s.bandwidth_hz) && s.bandwidth_hz > 0 && s.bandwidth_hz <= nyquist, p + ".bandwidth_hz",
                     "must be in (0, " + format_number(nyquist) + "] Hz (the Nyquist frequency), got " + format_number(s.bandwidth_hz));
    FFTUNE_CHECK_ARG(s.width_samples >= 1 && s.width_samples <= N, p + ".width_samples", "must be 1 … trial length");
    FFTUNE_CHECK_ARG(std::isfinite(s.time_s) && s.time_s >= 0 && s.time_s <= static_cast<double>(N - 1) * T, p + ".time_s",
                     "must lie within the trial (0 … " + format_number(static_cast<double>(N - 1) * T) + " s)");
    const double centre = s.time_s / T;
    const double half = 0.5 * (s.width_samples - 1);
    const Eigen::Index a = std::max<Eigen::Index>(0, static_cast<Eigen::Index>(std::ceil(centre - half - 1e-9)));
    const Eigen::Index b = std::min<Eigen::Index>(N - 1, static_cast<Eigen::Index>(std::floor(centre + half + 1e-9)));
    for (Eigen::Index k = a; k <= b; ++k) omega(k) = std::max(omega(k), s.bandwidth_hz);
  }
  if (spec.smoothing_samples <= 1) return omega;
  const int W = spec.smoothing_samples;
  Eigen::VectorXd smoothed(N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Index b = std::max<Eigen::Index>(0, k - W / 2), e = std::min<Eigen::Index>(N, k - W / 2 + W);
    smoothed(k) = omega.segment(b, e - b).mean();
  }
  return smoothed;
}

}  // namespace fftune
