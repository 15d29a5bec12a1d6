#include "core/lti/loop_analysis.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/lti/conversions.h"
#include "core/presets/presets.h"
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

// A loop whose |L| dips through 0 dB in its integrator region (0.4 and 0.6 Hz, phase −100°:
// PM 80°) below the crossover that decides its robustness (90 Hz, phase −140°: PM 40°), given in
// closed form: log10|L| = −(x − x₁)(x − x₂)(x − x₃), x = log10 f. The headline crossover is
// MATLAB margin()'s — the smallest |phase margin| — not the lowest (issue 18 item 6).
TEST(SisoMargins, TheHeadlineCrossoverIsTheOneWithTheSmallestPhaseMargin) {
  const double x1 = std::log10(0.4), x2 = std::log10(0.6), x3 = std::log10(90.0);
  auto L = [&](double f) {
    const double x = std::log10(f);
    const double magnitude = std::pow(10.0, -(x - x1) * (x - x2) * (x - x3));
    const double phase_deg = -120.0 - 20.0 * std::tanh(std::log(f / 5.0));  // −100° well below 5 Hz, −140° well above
    return std::polar(magnitude, phase_deg * std::numbers::pi / 180.0);
  };
  const SisoMargins m = siso_margins(L, 0.01, 1000.0);
  ASSERT_EQ(m.gain_crossovers.size(), 3u);
  EXPECT_NEAR(m.bandwidth_hz(), 0.4, 1e-6);  // the lowest, still reported
  EXPECT_NEAR(m.crossover_hz(), 90.0, 1e-6);
  const double expected_pm = 180.0 - 120.0 - 20.0 * std::tanh(std::log(90.0 / 5.0));
  EXPECT_NEAR(m.phase_margin_deg(), expected_pm, 1e-6);
  ASSERT_NE(m.headline_crossover(), nullptr);
  EXPECT_EQ(m.headline_crossover(), &m.gain_crossovers[2]);
  EXPECT_GT(m.gain_crossovers[0].phase_margin_deg, 75.0);
}

// dai-double-mass: the 700 Hz resonance lifts |L| above 1 from 601 to 757 Hz (PM −91° and
// +81.7° there); the headline is the 176 Hz bandwidth crossover with 44.5°, 44.5° from −1
// against 91° and 81.7°.
TEST(SisoMargins, APhaseStabilizedResonanceIsNotTheHeadline) {
  const AxisModel axis = make_preset("dai-double-mass");
  const SisoMargins m = analyze_loop(axis.plant, axis.feedback, 0.1, 0.0, 4000).channels.at(0);
  ASSERT_EQ(m.gain_crossovers.size(), 3u);
  EXPECT_NEAR(m.gain_crossovers[1].phase_margin_deg, -91.04, 0.01);
  EXPECT_NEAR(m.crossover_hz(), 176.08, 0.01);
  EXPECT_NEAR(m.phase_margin_deg(), 44.52, 0.01);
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
