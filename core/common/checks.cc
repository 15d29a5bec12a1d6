#include "core/common/checks.h"

#include "core/common/format.h"

namespace fftune {

void require_positive(double x, const std::string& field) {
  FFTUNE_CHECK_ARG(std::isfinite(x) && x > 0.0, field, "must be finite and > 0, got " + format_number(x));
}

}  // namespace fftune
