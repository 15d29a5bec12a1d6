#pragma once
/// @file
/// SISO zero/pole/gain form G(x) = k ∏(x − z_i) / ∏(x − p_i).

#include <Eigen/Core>
#include <complex>

#include "core/lti/time_base.h"

namespace fftune {

/// SISO system in factored form. Zeros and poles are stored sorted (real ones first, then
/// conjugate pairs, see sort_conjugate_pairs) and exactly conjugate-symmetric.
class Zpk {
 public:
  /// @throws InvalidArgument("zeros"|"poles"|"gain") on non-finite values, roots not closed
  ///         under conjugation, or a zero gain with zeros given.
  Zpk(Eigen::VectorXcd zeros, Eigen::VectorXcd poles, double gain, TimeBase time_base);

  const Eigen::VectorXcd& zeros() const noexcept { return zeros_; }
  const Eigen::VectorXcd& poles() const noexcept { return poles_; }
  double gain() const noexcept { return gain_; }
  const TimeBase& time_base() const noexcept { return time_base_; }

  std::complex<double> evaluate(std::complex<double> x) const;
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// #poles − #zeros.
  int relative_degree() const { return static_cast<int>(poles_.size() - zeros_.size()); }
  bool is_stable() const;
  /// G(1) (discrete) or G(0) (continuous); ±inf for a pole there.
  double dc_gain() const;

 private:
  Eigen::VectorXcd zeros_;
  Eigen::VectorXcd poles_;
  double gain_;
  TimeBase time_base_;
};

}  // namespace fftune
