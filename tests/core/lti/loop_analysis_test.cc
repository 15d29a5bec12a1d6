#include "core/lti/loop_analysis.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/lti/conversions.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

TEST(SisoMargins, IntegratorWithDelayHasClosedFormMargins) {
  // L(jω) = (ω_c/jω) e^{−jωτ}: |L| = 1 at ω_c, PM = 90° − ω_c τ (deg), phase crossover at
  // ω_180 = π/(2τ) with GM = −20 log10(ω_c/ω_180).
  const double wc = 2 * std::numbers::pi * 50.0, tau = 1e-3;
  auto L = [&](double f) {
    const double w = 2 * std::numbers::pi * f;
    return wc / std::complex<double>(0, w) * std::exp(std::complex<double>(0, -w * tau));
  };
  const SisoMargins m = siso_margins(L, 1.0, 400.0);
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  EXPECT_NEAR(m.bandwidth_hz(), 50.0, 1e-6);
  EXPECT_NEAR(m.phase_margin_deg(), 90.0 - wc * tau * 180.0 / std::numbers::pi, 1e-6);
  ASSERT_GE(m.phase_crossovers.size(), 1u);
  const double w180 = std::numbers::pi / (2 * tau);
  EXPECT_NEAR(m.phase_crossovers[0].frequency_hz, w180 / (2 * std::numbers::pi), 1e-6);
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, -20 * std::log10(wc / w180), 1e-6);
}

TEST(SisoMargins, RejectsBadGrid) {
  auto L = [](double) { return std::complex<double>(1, 0); };
  EXPECT_TRUE(testing::throws_invalid([&] { siso_margins(L, 0.0, 10.0); }, "f_min_hz"));
  EXPECT_TRUE(testing::throws_invalid([&] { siso_margins(L, 10.0, 1.0); }, "f_max_hz"));
}

TEST(AnalyzeLoop, UnstableClosedLoopIsReported) {
  // P = 1/(z − 1) with gain 3: closed-loop pole at 1 − 3 = −2.
  const auto P = StateSpace::discrete(Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                      Eigen::MatrixXd::Zero(1, 1), 1e-3);
  const auto K = StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, 3.0), TimeBase::discrete(1e-3));
  const LoopAnalysis a = analyze_loop(P, K, 0.1);
  EXPECT_FALSE(a.closed_loop_stable);
  EXPECT_NEAR(a.closed_loop_spectral_radius, 2.0, 1e-12);
}

}  // namespace
}  // namespace fftune
