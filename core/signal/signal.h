#pragma once
/// @file
/// Sampled multichannel signals. Every signal carries its sample time (DESIGN.md).

#include <Eigen/Core>
#include <string>
#include <utility>

namespace fftune {

/// A finite sampled signal x[k], k = 0 … N−1, on c channels, at sample time T seconds.
/// Stored as an N × c matrix (one column per channel, contiguous).
class Signal {
 public:
  /// @throws InvalidArgument("samples") on non-finite entries or zero channels;
  ///         ("sample_time_s") unless T > 0.
  Signal(Eigen::MatrixXd samples, double sample_time_s);
  /// N samples of c channels, all zero.
  static Signal zeros(Eigen::Index length, Eigen::Index channels, double sample_time_s);

  const Eigen::MatrixXd& samples() const noexcept { return samples_; }
  /// The samples moved out of a signal that is going away (no copy of a long trial).
  Eigen::MatrixXd release_samples() && noexcept { return std::move(samples_); }
  double sample_time_s() const noexcept { return sample_time_s_; }
  Eigen::Index length() const noexcept { return samples_.rows(); }
  Eigen::Index channels() const noexcept { return samples_.cols(); }
  /// N·T.
  double duration_s() const noexcept { return static_cast<double>(length()) * sample_time_s_; }
  /// Sample times k·T, k = 0 … N−1.
  Eigen::VectorXd times_s() const;
  /// One channel as a vector. @throws InvalidArgument("channel") if out of range.
  Eigen::VectorXd channel(Eigen::Index index) const;

 private:
  Eigen::MatrixXd samples_;
  double sample_time_s_;
};

/// What a finite signal is taken to be beyond its last sample (by filters that look ahead).
enum class SignalExtension {
  kZero,     ///< zero (an error or a feedforward signal)
  kHoldLast  ///< its last value, held (a position, an output or a control signal that ends at rest, not at zero)
};

/// @throws InvalidArgument(field) unless a and b have the same sample time (to 1e-12 relative)
///         and length.
void require_compatible(const Signal& a, const Signal& b, const std::string& field);

/// @throws InvalidArgument(field) unless the signal's sample time equals T (to 1e-12 relative).
void require_sample_time(const Signal& signal, double sample_time_s, const std::string& field);

}  // namespace fftune
