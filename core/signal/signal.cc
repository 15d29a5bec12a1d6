#include "core/signal/signal.h"

#include <cmath>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Signal::Signal(Eigen::MatrixXd samples, double sample_time_s) : samples_(std::move(samples)), sample_time_s_(sample_time_s) {
  require_positive(sample_time_s, "sample_time_s");
  FFTUNE_CHECK_ARG(samples_.cols() > 0, "samples", "a signal needs at least one channel");
  require_finite(samples_, "samples");
}

Signal Signal::zeros(Eigen::Index length, Eigen::Index channels, double sample_time_s) {
  FFTUNE_CHECK_ARG(length >= 0, "length", "must be >= 0");
  return Signal(Eigen::MatrixXd::Zero(length, channels), sample_time_s);
}

Eigen::VectorXd Signal::times_s() const {
  return Eigen::VectorXd::LinSpaced(length(), 0.0, static_cast<double>(length() - 1)) * sample_time_s_;
}

Eigen::VectorXd Signal::channel(Eigen::Index index) const {
  FFTUNE_CHECK_ARG(index >= 0 && index < channels(), "channel",
                   "index " + std::to_string(index) + " out of range for " + std::to_string(channels()) + " channels");
  return samples_.col(index);
}

void require_sample_time(const Signal& signal, double sample_time_s, const std::string& field) {
  FFTUNE_CHECK_ARG(std::abs(signal.sample_time_s() - sample_time_s) <= 1e-12 * sample_time_s, field,
                   "sample time " + format_number(signal.sample_time_s()) + " s differs from the expected " +
                       format_number(sample_time_s) + " s");
}

void require_compatible(const Signal& a, const Signal& b, const std::string& field) {
  require_sample_time(b, a.sample_time_s(), field);
  FFTUNE_CHECK_ARG(a.length() == b.length(), field,
                   "length " + std::to_string(b.length()) + " differs from " + std::to_string(a.length()));
}

}  // namespace fftune
