#include "web/plot/ticks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/error.h"

namespace fftune::plot {
namespace {

std::vector<double> values(const TickSet& t) {
  std::vector<double> v;
  for (const Tick& k : t.major) v.push_back(k.value);
  return v;
}

std::vector<std::string> labels(const TickSet& t) {
  std::vector<std::string> v;
  for (const Tick& k : t.major) v.push_back(k.label);
  return v;
}

// Mantissa of a positive step in [1, 10).
double mantissa(double step) { return step / std::pow(10.0, std::floor(std::log10(step) + 1e-12)); }

TEST(LinearTicks, ZeroToPointThreeGivesTwentiethsWhenRoomForSeven) {
  const TickSet t = linear_ticks(0.0, 0.3, 8);
  ASSERT_EQ(t.major.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(t.major[k].value, 0.05 * static_cast<double>(k), 1e-15);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"0.00", "0.05", "0.10", "0.15", "0.20", "0.25", "0.30"}));
}

TEST(LinearTicks, ZeroToPointThreeGivesTenthsWhenFewerTicksFit) {
  const TickSet t = linear_ticks(0.0, 0.3, 5);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"0.0", "0.1", "0.2", "0.3"}));
}

// Iteration axes: whole steps only. Four iterations with room for nine ticks would get 0.5 steps
// under the plain rule ("1.0, 1.5, …"); the integer rule labels 1, 2, 3, 4, and wide spans still
// get 1-2-5 steps.
// A short panel (room for 4 ticks) of an error of ±45 nm: step 50 fits the count but leaves only 0
// inside, an axis without a scale (the pipeline's error figure did that). The step is 20: five
// ticks, two more than room — the axis then thins its labels if they collide.
TEST(LinearTicks, NeverFewerThanTwoMajorsWhenASmallerStepGivesThem) {
  const TickSet t = linear_ticks(-45.0, 45.0, 4);
  ASSERT_GE(t.major.size(), 2u);
  EXPECT_DOUBLE_EQ(t.step, 20.0);
  for (double lo : {-45.0, -41.6, -9.0, -0.44}) {
    const TickSet u = linear_ticks(lo, -lo, 4);
    EXPECT_GE(u.major.size(), 2u) << lo;
  }
}

TEST(LinearTicks, IntegerRuleNeverStepsBelowOne) {
  EXPECT_EQ(linear_ticks(1.0, 4.0, 9).step, 0.5);
  const TickSet t = linear_ticks(1.0, 4.0, 9, TickRule::integer);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"1", "2", "3", "4"}));
  EXPECT_EQ(linear_ticks(1.0, 2.0, 9, TickRule::integer).step, 1.0);
  EXPECT_EQ(linear_ticks(1.0, 60.0, 8, TickRule::integer).step, 10.0);
  EXPECT_EQ(linear_ticks(0.0, 400.0, 6, TickRule::integer).step, 100.0);
}

TEST(LinearTicks, LabelsCarryNoFloatingPointNoise) {
  const TickSet t = linear_ticks(0.0, 0.7, 8);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"}));
  EXPECT_EQ(t.major[3].value, 3 * 0.1);  // k·step, not 0.1 + 0.1 + 0.1
}

TEST(LinearTicks, CountAndStepAreNiceForRandomRanges) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> exponent(-9.0, 6.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double lo = unit(rng) * scale;
    double hi = unit(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-3 * scale) continue;
    const TickSet t = linear_ticks(lo, hi, 8);
    ASSERT_GE(t.major.size(), 3u) << lo << " " << hi;
    ASSERT_LE(t.major.size(), 8u) << lo << " " << hi;
    const double m = mantissa(t.step);
    EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << t.step;
    for (const Tick& k : t.major) {
      EXPECT_GE(k.value, lo - 1e-9 * (hi - lo));
      EXPECT_LE(k.value, hi + 1e-9 * (hi - lo));
    }
    // one number of decimals per axis
    const auto dot = t.major.front().label.find('.');
    for (const Tick& k : t.major) EXPECT_EQ(k.label.find('.') == std::string::npos, dot == std::string::npos) << k.label;
  }
}

TEST(LinearTicks, NegativeLabelsUseTheMinusSignAndZeroHasNoSign) {
  const TickSet t = linear_ticks(-1.0, 1.0, 5);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"\u22121.0", "\u22120.5", "0.0", "0.5", "1.0"}));
}

TEST(LinearTicks, TinyValuesGetAnEngineeringMultiplier) {
  const TickSet t = linear_ticks(0.0, 3e-6, 5);
  EXPECT_EQ(t.multiplier, "×10⁻⁶");
  EXPECT_EQ(labels(t), (std::vector<std::string>{"0", "1", "2", "3"}));
  EXPECT_NEAR(t.major[2].value, 2e-6, 1e-20);
}

TEST(LinearTicks, LargeValuesGetAnEngineeringMultiplier) {
  const TickSet t = linear_ticks(0.0, 250000.0, 6);
  EXPECT_EQ(t.multiplier, "×10³");
  EXPECT_EQ(t.major.back().label, "250");
}

TEST(LinearTicks, OrdinaryValuesHaveNoMultiplier) {
  EXPECT_TRUE(linear_ticks(0.0, 0.05, 6).multiplier.empty());
  EXPECT_TRUE(linear_ticks(-300.0, 12000.0, 6).multiplier.empty());
}

TEST(LinearTicks, PhaseTicksAreMultiplesOf45Or90Degrees) {
  for (auto [lo, hi] : {std::pair{-270.0, 0.0}, {-180.0, 180.0}, {-400.0, -90.0}, {-720.0, 0.0}}) {
    const TickSet t = linear_ticks(lo, hi, 8, TickRule::degrees);
    EXPECT_GE(t.major.size(), 3u);
    for (const Tick& k : t.major) EXPECT_EQ(std::fmod(k.value, 45.0), 0.0) << k.value;
  }
  EXPECT_EQ(linear_ticks(-270.0, 0.0, 8, TickRule::degrees).step, 45.0);
  EXPECT_EQ(linear_ticks(-180.0, 180.0, 8, TickRule::degrees).step, 90.0);
}

TEST(LinearTicks, DecibelTicksUse10Or20DecibelSteps) {
  EXPECT_EQ(linear_ticks(-100.0, 40.0, 8, TickRule::decibels).step, 20.0);
  EXPECT_EQ(linear_ticks(-60.0, 10.0, 8, TickRule::decibels).step, 10.0);
  EXPECT_EQ(linear_ticks(-100.0, 40.0, 8, TickRule::decibels).major.front().label, "\u2212100");
}

TEST(LinearTicks, RejectsEmptyRange) {
  EXPECT_THROW(linear_ticks(1.0, 1.0, 5), InvalidArgument);
  EXPECT_THROW(linear_ticks(0.0, std::nan(""), 5), InvalidArgument);
}

TEST(LogTicks, NanoToMilliGivesDecadesAsPowersOfTen) {
  const TickSet t = log_ticks(1e-9, 1e-3, 8);
  ASSERT_EQ(t.major.size(), 7u);
  for (int e = -9; e <= -3; ++e) EXPECT_NEAR(t.major[static_cast<std::size_t>(e + 9)].value, std::pow(10.0, e), 1e-20);
  EXPECT_EQ(t.major.front().label, "10⁻⁹");
  EXPECT_EQ(t.major.back().label, "10⁻³");
  EXPECT_EQ(t.minor.size(), 6u * 8u);  // 2…9 in each of six decades
  EXPECT_NEAR(t.minor.front(), 2e-9, 1e-22);
}

TEST(LogTicks, SmallSpanUsesPlainNumbers) {
  EXPECT_EQ(labels(log_ticks(1.0, 1000.0, 8)), (std::vector<std::string>{"1", "10", "100", "1000"}));
  EXPECT_EQ(labels(log_ticks(0.01, 1.0, 8)), (std::vector<std::string>{"0.01", "0.1", "1"}));
}

TEST(LogTicks, WideSpanUsesPowersOfTen) {
  EXPECT_EQ(labels(log_ticks(1.0, 1e4, 8)), (std::vector<std::string>{"10⁰", "10¹", "10²", "10³", "10⁴"}));
}

TEST(LogTicks, LessThanTwoDecadesFallsBackToOneTwoFive) {
  EXPECT_EQ(values(log_ticks(20.0, 500.0, 8)), (std::vector<double>{20.0, 50.0, 100.0, 200.0, 500.0}));
  EXPECT_EQ(labels(log_ticks(20.0, 500.0, 8)).front(), "20");
}

TEST(LogTicks, ManyDecadesAreThinnedToEveryFifth) {
  const TickSet t = log_ticks(1e-12, 1e12, 8);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"10⁻¹⁰", "10⁻⁵", "10⁰", "10⁵", "10¹⁰"}));
  EXPECT_EQ(t.minor.size(), 25u - 5u);  // the other decades
}

TEST(LogTicks, RejectsNonPositiveLimits) {
  try {
    log_ticks(0.0, 10.0, 5);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "limits");
    EXPECT_NE(std::string(e.what()).find("log"), std::string::npos);
  }
}

TEST(AutoLimits, LinearPadsThenRoundsToTheCoarsestGridWithinBudget) {
  // 0…0.3 padded by 4 % → [−0.012, 0.312]; step 0.05; step/2 = 0.025 would add 0.026 (> 5 % of the
  // span), step/5 = 0.01 adds 0.016: limits [−0.02, 0.32].
  const Limits l = auto_limits(Scale::linear, 0.0, 0.3, 8, TickRule::plain, kYPadding);
  EXPECT_NEAR(l.min, -0.02, 1e-12);
  EXPECT_NEAR(l.max, 0.32, 1e-12);
  // a coarse grid when it costs little: 0…0.98 → [−0.05, 1.05]... step 0.2, grid 0.1 adds too much, 0.05 fits
  const Limits m = auto_limits(Scale::linear, 0.0, 0.98, 8, TickRule::plain, kYPadding);
  EXPECT_NEAR(m.min, -0.05, 1e-12);
  EXPECT_NEAR(m.max, 1.05, 1e-12);
}

TEST(AutoLimits, IterationAxisWithDotsGetsHalfAStepOfRoom) {
  const Limits l = auto_limits(Scale::linear, 0.0, 15.0, 8, TickRule::plain, kXMarkerPadding);
  EXPECT_NEAR(l.min, -0.5, 1e-12);
  EXPECT_NEAR(l.max, 15.5, 1e-12);
}

TEST(AutoLimits, RejectsAbsurdPadding) { EXPECT_THROW(auto_limits(Scale::linear, 0.0, 1.0, 8, TickRule::plain, 2.0), InvalidArgument); }

TEST(AutoLimits, PhaseLimitsStayOnMultiplesOfFiveDegrees) {
  double step = 0.0;
  const Limits l = auto_limits(Scale::linear, -270.0, -10.0, 7, TickRule::degrees, kYPadding, &step);
  EXPECT_EQ(step, 45.0);
  EXPECT_EQ(std::fmod(l.min, 5.0), 0.0);
  EXPECT_EQ(std::fmod(l.max, 5.0), 0.0);
  EXPECT_LE(l.min, -270.0 - 0.04 * 260.0);
  EXPECT_GE(l.max, -10.0 + 0.04 * 260.0);
}

TEST(AutoLimits, LinearTightRoundsOutToHalfSteps) {
  const Limits l = auto_limits(Scale::linear, 0.0, 0.137, 8, TickRule::plain, 0.0);
  EXPECT_EQ(l.min, 0.0);
  EXPECT_NEAR(l.max, 0.14, 1e-12);
}

TEST(AutoLimits, ZeroWidthRangeIsWidened) {
  const Limits l = auto_limits(Scale::linear, 2.0, 2.0, 8, TickRule::plain, kYPadding);
  EXPECT_LT(l.min, 2.0);
  EXPECT_GT(l.max, 2.0);
}

TEST(AutoLimits, LogTightSnapsToMinorTicks) {
  const Limits l = auto_limits(Scale::log10, 1.0, 2500.0, 8, TickRule::plain, 0.0);
  EXPECT_NEAR(l.min, 1.0, 1e-12);
  EXPECT_NEAR(l.max, 3000.0, 1e-9);
}

TEST(AutoLimits, LogPaddedSnapsToOneTwoFive) {
  const Limits l = auto_limits(Scale::log10, 1e-7, 1e-4, 8, TickRule::plain, kYPadding);
  EXPECT_NEAR(l.min, 5e-8, 1e-20);
  EXPECT_NEAR(l.max, 2e-4, 1e-16);
}

TEST(ResolveTickRule, FollowsTheUnitInTheLabel) {
  EXPECT_EQ(resolve_tick_rule(TickRule::automatic, "phase (°)"), TickRule::degrees);
  EXPECT_EQ(resolve_tick_rule(TickRule::automatic, "phase (deg)"), TickRule::degrees);
  EXPECT_EQ(resolve_tick_rule(TickRule::automatic, "magnitude (dB)"), TickRule::decibels);
  EXPECT_EQ(resolve_tick_rule(TickRule::automatic, "time (s)"), TickRule::plain);
  EXPECT_EQ(resolve_tick_rule(TickRule::automatic, ""), TickRule::plain);
  EXPECT_EQ(resolve_tick_rule(TickRule::plain, "phase (°)"), TickRule::plain);
}

TEST(LabelWithMultiplier, GoesInsideTheUnitParentheses) {
  EXPECT_EQ(label_with_multiplier("position (m)", "×10⁻³"), "position (×10⁻³ m)");
  EXPECT_EQ(label_with_multiplier("count", "×10³"), "count (×10³)");
  EXPECT_EQ(label_with_multiplier("count", ""), "count");
}

TEST(FormatFixed, NeverPrintsNegativeZero) {
  EXPECT_EQ(format_fixed(-0.0, 2), "0.00");
  EXPECT_EQ(format_fixed(-1e-12, 1), "0.0");
  EXPECT_EQ(format_fixed(-2.5, 1), "\u22122.5");
}

TEST(PowerOfTenLabel, UsesSuperscripts) {
  EXPECT_EQ(power_of_ten_label(3), "10³");
  EXPECT_EQ(power_of_ten_label(-12), "10⁻¹²");
  EXPECT_EQ(power_of_ten_label(0), "10⁰");
}

}  // namespace
}  // namespace fftune::plot
