#include "core/common/checks.h"

#include "core/common/format.h"

namespace fftune {

void require_positive(double x, const std::string& field) {
  FFTUNE_CHECK_ARG(std::isfinite(x) && x > 0.0, field, "must be finite and > 0, got " + format_number(x));
}

void require_sample_time(double sample_time_s, const std::string& field) {
  FFTUNE_CHECK_ARG(std::isfinite(sample_time_s) && sample_time_s >= kMinSampleTimeS && sample_time_s <= kMaxSampleTimeS, field,
                   "must be a sample time between " + format_number(kMinSampleTimeS) + " s and " + format_number(kMaxSampleTimeS) +
                       " s, got " + format_number(sample_time_s));
}

}  // namespace fftune
