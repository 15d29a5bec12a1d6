#include "core/lti/zpk.h"

#include <cmath>
#include <limits>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/lti/polynomial.h"
#include "core/lti/stability.h"

namespace fftune {

Zpk::Zpk(Eigen::VectorXcd zeros, Eigen::VectorXcd poles, double gain, TimeBase time_base)
    : gain_(gain), time_base_(time_base) {
  require_finite(zeros, "zeros");
  require_finite(poles, "poles");
  FFTUNE_CHECK_ARG(std::isfinite(gain), "gain", "must be finite");
  zeros_ = sort_conjugate_pairs(zeros, "zeros");
  poles_ = sort_conjugate_pairs(poles, "poles");
}

std::complex<double> Zpk::evaluate(std::complex<double> x) const {
  std::complex<double> value = gain_;
  for (Eigen::Index i = 0; i < zeros_.size(); ++i) value *= (x - zeros_(i));
  for (Eigen::Index i = 0; i < poles_.size(); ++i) value /= (x - poles_(i));
  return value;
}

Eigen::VectorXcd Zpk::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  require_finite(frequencies_hz, "frequencies_hz");
  Eigen::VectorXcd out(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i) out(i) = evaluate(time_base_.frequency_point(frequencies_hz(i)));
  return out;
}

bool Zpk::is_stable() const { return roots_are_stable(poles_, time_base_); }

double Zpk::dc_gain() const {
  const std::complex<double> x = time_base_.is_discrete() ? 1.0 : 0.0;
  std::complex<double> n = gain_;
  for (Eigen::Index i = 0; i < zeros_.size(); ++i) n *= (x - zeros_(i));
  std::complex<double> d = 1.0;
  for (Eigen::Index i = 0; i < poles_.size(); ++i) d *= (x - poles_(i));
  if (d == 0.0) {
    if (n == 0.0) return std::numeric_limits<double>::quiet_NaN();
    return std::copysign(std::numeric_limits<double>::infinity(), n.real());
  }
  return (n / d).real();
}

}  // namespace fftune
