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

}  // namespace fftune
