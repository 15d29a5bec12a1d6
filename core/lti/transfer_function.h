#pragma once
/// @file
/// SISO rational transfer function G(x) = num(x)/den(x), coefficients in descending powers of x,
/// x = s (continuous) or z (discrete). A continuous transfer function may carry an input delay
/// e^{-τ s}; it is exact in frequency responses and approximated by Padé before discretization
/// (lti/discretize.h).

#include <Eigen/Core>
#include <complex>

#include "core/lti/time_base.h"

namespace fftune {

/// SISO transfer function num(x)/den(x).
///
/// Invariants: den[0] ≠ 0 (a leading denominator coefficient of zero is a caller error), all
/// coefficients finite, num trimmed of exact leading zeros, den not the zero polynomial. The
/// coefficients are stored as given (not normalized to a monic denominator).
class TransferFunction {
 public:
  /// @param num numerator coefficients, descending powers (exact leading zeros are dropped).
  /// @param den denominator coefficients, descending powers; den[0] must be non-zero.
  /// @param time_base continuous or discrete.
  /// @param input_delay_s input delay τ ≥ 0 (continuous time only).
  /// @throws InvalidArgument("num"|"den"|"input_delay_s") on non-finite coefficients, empty
  ///         vectors, den[0] = 0, or a delay on a discrete system / a negative delay.
  TransferFunction(Eigen::VectorXd num, Eigen::VectorXd den, TimeBase time_base, double input_delay_s = 0.0);

  /// Discrete-time transfer function in z with sample time T.
  static TransferFunction discrete(Eigen::VectorXd num, Eigen::VectorXd den, double sample_time_s) {
    return TransferFunction(std::move(num), std::move(den), TimeBase::discrete(sample_time_s));
  }
  /// Continuous-time transfer function in s, optionally with input delay τ (s).
  static TransferFunction continuous(Eigen::VectorXd num, Eigen::VectorXd den, double input_delay_s = 0.0) {
    return TransferFunction(std::move(num), std::move(den), TimeBase::continuous(), input_delay_s);
  }

  const Eigen::VectorXd& num() const noexcept { return num_; }
  const Eigen::VectorXd& den() const noexcept { return den_; }
  const TimeBase& time_base() const noexcept { return time_base_; }
  double input_delay_s() const noexcept { return input_delay_s_; }

  /// G at a point x of the complex plane (without the input delay factor).
  std::complex<double> evaluate(std::complex<double> x) const;
  /// G at frequencies f (Hz): x = j2πf or e^{j2πfT}; includes e^{-j2πfτ} for a delayed
  /// continuous system.
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;

  /// Roots of num (the zeros; no cancellation with poles is attempted).
  Eigen::VectorXcd zeros() const;
  /// Roots of den.
  Eigen::VectorXcd poles() const;
  /// deg(den) − deg(num). Negative for an improper (non-causal) transfer function.
  int relative_degree() const;
  /// True iff every pole lies strictly inside the unit circle (discrete) or the open left
  /// half-plane (continuous).
  bool is_stable() const;
  /// Static gain G(1) (discrete) or G(0) (continuous); ±inf for a pole at that point.
  double dc_gain() const;

 private:
  Eigen::VectorXd num_;
  Eigen::VectorXd den_;
  TimeBase time_base_;
  double input_delay_s_;
};

}  // namespace fftune
