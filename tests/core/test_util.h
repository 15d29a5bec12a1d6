#pragma once
// Helpers shared by the core test suites.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <complex>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace fftune::testing {

/// Max |a − b| / max(1, |b|) over entries.
template <typename A, typename B>
double max_relative_error(const A& a, const B& b) {
  double worst = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / std::max(1.0, std::abs(b(i, j))));
  return worst;
}

/// True if every root in `expected` has a distinct partner in `actual` within tol (relative to
/// max(1, |root|)), and the counts agree.
inline ::testing::AssertionResult same_roots(const Eigen::VectorXcd& actual, const Eigen::VectorXcd& expected, double tol) {
  if (actual.size() != expected.size())
    return ::testing::AssertionFailure() << "got " << actual.size() << " roots, expected " << expected.size();
  std::vector<bool> used(static_cast<std::size_t>(actual.size()), false);
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    Eigen::Index best = -1;
    double best_d = 0;
    for (Eigen::Index j = 0; j < actual.size(); ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      const double d = std::abs(actual(j) - expected(i));
      if (best < 0 || d < best_d) {
        best = j;
        best_d = d;
      }
    }
    if (best_d > tol * std::max(1.0, std::abs(expected(i))))
      return ::testing::AssertionFailure() << "root " << expected(i) << " not found (nearest " << actual(best) << ")";
    used[static_cast<std::size_t>(best)] = true;
  }
  return ::testing::AssertionSuccess();
}

/// Runs f, expects fftune::InvalidArgument with the given field and a message containing `needle`.
template <typename F>
::testing::AssertionResult throws_invalid(F&& f, const std::string& field, const std::string& needle = "") {
  try {
    f();
  } catch (const InvalidArgument& e) {
    if (e.field() != field) return ::testing::AssertionFailure() << "field '" << e.field() << "' != '" << field << "': " << e.what();
    if (!needle.empty() && std::string(e.what()).find(needle) == std::string::npos)
      return ::testing::AssertionFailure() << "message '" << e.what() << "' lacks '" << needle << "'";
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

/// The analytic signal x + i H{x} by direct convolution with the ideal discrete Hilbert transformer
/// h[n] = 2/(πn) for odd n, 0 for even n (Oppenheim & Schafer, sec. 12.2), x zero outside its
/// support: O(N²), an oracle independent of the FFT.
inline Eigen::VectorXcd slow_analytic_signal(const Eigen::VectorXd& x) {
  const Eigen::Index n = x.size();
  Eigen::VectorXcd z(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    double h = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Index d = k - j;
      if (d % 2 != 0) h += 2.0 / (3.14159265358979323846 * static_cast<double>(d)) * x(j);
    }
    z(k) = {x(k), h};
  }
  return z;
}

}  // namespace fftune::testing
