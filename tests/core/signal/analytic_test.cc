#include "core/signal/analytic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

// x = exp(−(k − k0)²/s²) cos(ω₀ k): the envelope's spectrum (width ~ 1/s) lies far below ω₀ and
// above it up to π, so z = exp(−(k − k0)²/s²) e^{iω₀k} (Bedrosian) — a closed form.
Eigen::VectorXd burst(int n, double k0, double s, double omega) {
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) x(k) = std::exp(-std::pow((k - k0) / s, 2)) * std::cos(omega * k);
  return x;
}

TEST(AnalyticSignal, OfABurstIsItsEnvelopeTimesTheComplexCarrier) {
  const int n = 600;
  const double omega = 0.9;
  const Eigen::VectorXcd z = analytic_signal(burst(n, 300, 20, omega));
  double worst = 0;
  for (int k = 0; k < n; ++k) {
    const std::complex<double> expected = std::exp(-std::pow((k - 300) / 20.0, 2)) * std::exp(std::complex<double>(0, omega * k));
    worst = std::max(worst, std::abs(z(k) - expected));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(AnalyticSignal, RealPartIsTheSignalAndTheBandEdgeRemovesWhatLiesBelow) {
  const int n = 800;
  // A slow burst at ω = 0.2 plus a fast one at ω = 2.0, both narrow-band (s = 40: width ~ 0.05).
  const Eigen::VectorXd slow = burst(n, 400, 40, 0.2), fast = burst(n, 400, 40, 2.0);
  const Eigen::VectorXcd z = analytic_signal(slow + fast);
  EXPECT_LT((z.real() - (slow + fast)).cwiseAbs().maxCoeff(), 1e-12);
  // With the edge at ν₀ = 0.1 cycles/sample (ω = 0.63) only the fast burst remains.
  const Eigen::VectorXcd high = analytic_signal(slow + fast, 0.1);
  const Eigen::VectorXcd fast_only = analytic_signal(fast);
  EXPECT_LT((high - fast_only).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(testing::throws_invalid([&] { analytic_signal(slow, 0.5); }, "min_frequency_cycles_per_sample"));
  EXPECT_TRUE(testing::throws_invalid([&] { analytic_signal(Eigen::VectorXd()); }, "x"));
}

TEST(AnalyticSignal, EqualsTheIdealHilbertTransformerForAZeroMeanSignal) {
  // Zero mean: the FFT's circular kernel differs from the ideal one by ≈ 2/(πL) Σ x (zero here)
  // plus terms of order N/L² (L = 512): 1e-4 on samples of order 1.
  const int n = 200;
  Eigen::VectorXd x(n), bell(n);
  for (int k = 0; k < n; ++k) {
    bell(k) = std::pow(std::sin(std::numbers::pi * k / (n - 1)), 2);
    x(k) = bell(k) * (std::sin(0.37 * k) + 0.4 * std::cos(2.9 * k) + 0.2 * ((k * 7919) % 13 - 6) / 6.0);
  }
  x -= (x.sum() / bell.sum()) * bell;
  EXPECT_LT((analytic_signal(x) - testing::slow_analytic_signal(x)).cwiseAbs().maxCoeff(), 1e-4);
}

}  // namespace
}  // namespace fftune
