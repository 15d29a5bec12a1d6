#include "core/trajectory/triangle.h"

#include <cmath>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Reference triangle_reference(const TriangleSpec& spec, double sample_time_s) {
  require_sample_time(sample_time_s, "sample_time_s");
  require_positive(spec.period_s, "period_s");
  FFTUNE_CHECK_ARG(std::isfinite(spec.amplitude) && spec.amplitude != 0.0, "amplitude", "must be finite and non-zero");
  FFTUNE_CHECK_ARG(spec.periods >= 1 && spec.periods <= 100000, "periods", "must be between 1 and 100000");
  FFTUNE_CHECK_ARG(std::isfinite(spec.delay_s) && spec.delay_s >= 0.0, "delay_s", "must be finite and >= 0");
  FFTUNE_CHECK_ARG(std::isfinite(spec.dwell_s) && spec.dwell_s >= 0.0, "dwell_s", "must be finite and >= 0");
  FFTUNE_CHECK_ARG(spec.period_s >= 4.0 * sample_time_s, "period_s",
                   "must be at least 4 samples (" + format_number(4.0 * sample_time_s) + " s)");
  const double T = sample_time_s;
  const double active = spec.periods * spec.period_s;
  const double total = spec.delay_s + active + spec.dwell_s;
  FFTUNE_CHECK_ARG(total / T < 1e7, "period_s", "the reference would exceed 10^7 samples");
  const Eigen::Index N = static_cast<Eigen::Index>(std::llround(total / T)) + 1;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(N, 1);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * T - spec.delay_s;
    if (t < 0.0 || t >= active) continue;
    const double phase = std::fmod(t / spec.period_s, 1.0);
    p(k, 0) = spec.amplitude * (phase < 0.5 ? 2.0 * phase : 2.0 - 2.0 * phase);
  }
  return reference_from_samples(p, T);
}

}  // namespace fftune
