#pragma once
/// @file
/// Argument checks shared by the core's public functions.

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "core/common/error.h"

namespace fftune {

/// @throws InvalidArgument naming `field` and the first offending entry unless every entry of m
///         (real or complex) is finite.
template <typename Derived>
void require_finite(const Eigen::DenseBase<Derived>& m, const std::string& field) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(std::abs(m(i, j)))) {
        const std::string where = m.cols() == 1 ? "[" + std::to_string(i) + "]"
                                                : "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
        throw InvalidArgument(field, "entry " + where + " is not finite");
      }
    }
  }
}

/// @throws InvalidArgument naming `field` unless x is finite and > 0.
void require_positive(double x, const std::string& field);

/// The sample times fftune plans and generates signals for: 0.1 µs (10 MHz) … 10 s. Outside
/// them a planner's sample counts and integrator sums lose meaning (at 1e150 s a fourth-order
/// plan needs T⁴ = 1e600: it overflowed and looped for minutes).
inline constexpr double kMinSampleTimeS = 1e-7;
inline constexpr double kMaxSampleTimeS = 10.0;
/// @throws InvalidArgument naming `field` unless kMinSampleTimeS ≤ T ≤ kMaxSampleTimeS.
void require_sample_time(double sample_time_s, const std::string& field);

/// The most samples a generated signal (a planned reference) may have, checked before
/// anything is allocated.
inline constexpr double kMaxGeneratedSamples = 1e7;

}  // namespace fftune
