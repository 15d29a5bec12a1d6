#include "core/lti/transfer_function.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/polynomial.h"
#include "core/lti/stability.h"

namespace fftune {

TransferFunction::TransferFunction(Eigen::VectorXd num, Eigen::VectorXd den, TimeBase time_base,
                                   double input_delay_s)
    : time_base_(time_base), input_delay_s_(input_delay_s) {
  FFTUNE_CHECK_ARG(num.size() > 0, "num", "must have at least one coefficient");
  FFTUNE_CHECK_ARG(den.size() > 0, "den", "must have at least one coefficient");
  require_finite(num, "num");
  require_finite(den, "den");
  FFTUNE_CHECK_ARG(den(0) != 0.0, "den",
                   "leading coefficient den[0] is zero; give the denominator without leading zeros");
  FFTUNE_CHECK_ARG(std::isfinite(input_delay_s) && input_delay_s >= 0.0, "input_delay_s",
                   "must be finite and >= 0, got " + format_number(input_delay_s));
  FFTUNE_CHECK_ARG(input_delay_s == 0.0 || time_base.is_continuous(), "input_delay_s",
                   "an input delay is only supported on continuous-time models");
  num_ = poly_trim(num);
  den_ = std::move(den);
}

std::complex<double> TransferFunction::evaluate(std::complex<double> x) const {
  return poly_evaluate(num_, x) / poly_evaluate(den_, x);
}

Eigen::VectorXcd TransferFunction::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  require_finite(frequencies_hz, "frequencies_hz");
  Eigen::VectorXcd out(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i) {
    std::complex<double> value = evaluate(time_base_.frequency_point(frequencies_hz(i)));
    if (input_delay_s_ > 0.0) value *= std::polar(1.0, -2.0 * std::numbers::pi * frequencies_hz(i) * input_delay_s_);
    out(i) = value;
  }
  return out;
}

Eigen::VectorXcd TransferFunction::zeros() const { return poly_roots(num_); }

Eigen::VectorXcd TransferFunction::poles() const { return poly_roots(den_); }

int TransferFunction::relative_degree() const { return poly_degree(den_) - poly_degree(num_); }

bool TransferFunction::is_stable() const { return roots_are_stable(poles(), time_base_); }

double TransferFunction::dc_gain() const {
  const double x = time_base_.is_discrete() ? 1.0 : 0.0;
  const double n = poly_evaluate(num_, x).real();
  const double d = poly_evaluate(den_, x).real();
  if (d == 0.0) {
    if (n == 0.0) return std::numeric_limits<double>::quiet_NaN();
    return std::copysign(std::numeric_limits<double>::infinity(), n);
  }
  return n / d;
}

}  // namespace fftune
