#pragma once
/// @file
/// The time base of a system or signal: continuous time (Laplace variable s) or discrete time
/// (shift operator z) with a sample time in seconds. Replaces an overloaded "dt" (STYLE.md).

#include <complex>
#include <string>

namespace fftune {

/// Continuous time, or discrete time with sample time T > 0 s.
class TimeBase {
 public:
  /// Continuous time (s-domain).
  static TimeBase continuous() { return TimeBase(0.0); }
  /// Discrete time with sample time T.
  /// @throws InvalidArgument("sample_time_s") unless T is finite and > 0.
  static TimeBase discrete(double sample_time_s);

  bool is_discrete() const noexcept { return sample_time_s_ > 0.0; }
  bool is_continuous() const noexcept { return sample_time_s_ == 0.0; }

  /// Sample time T in seconds. @throws InvalidArgument if continuous.
  double sample_time_s() const;
  /// Nyquist frequency 1/(2T) in Hz. @throws InvalidArgument if continuous.
  double nyquist_hz() const;

  /// The point at which a transfer function is evaluated for frequency f Hz:
  /// s = j 2πf (continuous) or z = exp(j 2πf T) (discrete).
  std::complex<double> frequency_point(double frequency_hz) const;

  /// "continuous" or "discrete (T = … s)".
  std::string describe() const;

  bool operator==(const TimeBase& other) const noexcept { return sample_time_s_ == other.sample_time_s_; }

 private:
  explicit TimeBase(double sample_time_s) : sample_time_s_(sample_time_s) {}
  double sample_time_s_;  // 0 encodes continuous time; never exposed as such.
};

/// @throws InvalidArgument(field) unless a and b are the same time base.
void require_same_time_base(const TimeBase& a, const TimeBase& b, const std::string& field);

}  // namespace fftune
