#include "core/lti/time_base.h"

#include <cmath>
#include <numbers>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

TimeBase TimeBase::discrete(double sample_time_s) {
  require_positive(sample_time_s, "sample_time_s");
  return TimeBase(sample_time_s);
}

double TimeBase::sample_time_s() const {
  FFTUNE_CHECK_ARG(is_discrete(), "sample_time_s", "a continuous-time system has no sample time");
  return sample_time_s_;
}

double TimeBase::nyquist_hz() const { return 0.5 / sample_time_s(); }

std::complex<double> TimeBase::frequency_point(double frequency_hz) const {
  const double omega = 2.0 * std::numbers::pi * frequency_hz;
  if (is_continuous()) return {0.0, omega};
  return std::polar(1.0, omega * sample_time_s_);
}

std::string TimeBase::describe() const {
  if (is_continuous()) return "continuous";
  return "discrete (T = " + format_number(sample_time_s_) + " s)";
}

void require_same_time_base(const TimeBase& a, const TimeBase& b, const std::string& field) {
  FFTUNE_CHECK_ARG(a == b, field, "time bases differ: " + a.describe() + " vs " + b.describe());
}

}  // namespace fftune
