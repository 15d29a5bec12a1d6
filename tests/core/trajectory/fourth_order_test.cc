#include "core/trajectory/fourth_order.h"

#include <gtest/gtest.h>

#include <limits>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;

void expect_consistent_chain(const Reference& r) {
  const double T = r.sample_time_s();
  for (int order = 0; order < 4; ++order) {
    const Eigen::MatrixXd& x = r.derivative(order).samples();
    const Eigen::MatrixXd& d = r.derivative(order + 1).samples();
    const double scale = d.cwiseAbs().maxCoeff();
    const Eigen::Index N = x.rows();
    const Eigen::MatrixXd diff = (x.bottomRows(N - 1) - x.topRows(N - 1)) / T;
    EXPECT_LT((diff - d.topRows(N - 1)).cwiseAbs().maxCoeff(), 1e-9 * scale) << "order " << order;
    EXPECT_EQ(d(N - 1, 0), 0.0) << "at rest at the end, order " << order + 1;
  }
}

// Seed 000 Table II trajectories one and two at T = 200 µs.
class Seed000Trajectories : public ::testing::TestWithParam<FourthOrderSpec> {};

TEST_P(Seed000Trajectories, MeetBoundsAndDistanceExactly) {
  const FourthOrderSpec spec = GetParam();
  const FourthOrderProfile p = plan_fourth_order(spec, 200e-6);
  const Reference& r = p.reference;
  constexpr double kSlack = 1.0 + 1e-12;
  EXPECT_NEAR(r.position.samples()(r.length() - 1, 0), spec.distance, 1e-12 * spec.distance);
  EXPECT_NEAR(r.position.samples()(p.move_end_sample, 0), spec.distance, 1e-12 * spec.distance);
  EXPECT_LE(r.velocity.samples().cwiseAbs().maxCoeff(), spec.velocity * kSlack);
  EXPECT_LE(r.acceleration.samples().cwiseAbs().maxCoeff(), spec.acceleration * kSlack);
  EXPECT_LE(r.jerk.samples().cwiseAbs().maxCoeff(), spec.jerk * kSlack);
  EXPECT_LE(r.snap.samples().cwiseAbs().maxCoeff(), spec.snap * kSlack);
  // The binding bounds are nearly reached (rounding to samples only lowers them a little).
  EXPECT_GT(p.peak_velocity, 0.97 * spec.velocity);
  EXPECT_GT(p.peak_acceleration, 0.95 * spec.acceleration);
  expect_consistent_chain(r);
  // At rest before the move and during the dwell.
  EXPECT_EQ(r.position.samples()(0, 0), 0.0);
  const Eigen::Index rest = r.length() - p.move_end_sample;
  EXPECT_EQ(r.velocity.samples().bottomRows(rest).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.position.samples().bottomRows(rest).minCoeff(), r.position.samples()(r.length() - 1, 0));
}

INSTANTIATE_TEST_SUITE_P(Table2, Seed000Trajectories,
                         ::testing::Values(FourthOrderSpec{0.060, 0.600, 30.0, 2000.0, 6e6, 0.0, 0.02},
                                           FourthOrderSpec{0.060, 0.700, 25.0, 2500.0, 6e6, 0.005, 0.0}));

TEST(FourthOrder, SnapIsSymmetricPulseTrainOfTheStatedAmplitude) {
  const FourthOrderProfile p = plan_fourth_order({0.060, 0.600, 30.0, 2000.0, 6e6}, 200e-6);
  const Eigen::VectorXd s = p.reference.snap.channel(0);
  EXPECT_NEAR(s.cwiseAbs().maxCoeff(), p.snap_amplitude, 1e-9 * p.snap_amplitude);
  EXPECT_LE(p.snap_amplitude, 6e6);
  // Antisymmetric about the middle of the move: s(t) = −s(end − t).
  const Eigen::Index a = p.move_start_sample, b = p.move_end_sample;
  for (Eigen::Index k = a; k < b; ++k) EXPECT_NEAR(s(k), -s(a + b - 1 - k), 1e-9 * p.snap_amplitude);
}

TEST(FourthOrder, NegativeDistanceMirrorsThePositiveMove) {
  const FourthOrderProfile up = plan_fourth_order({0.01, 0.2, 5.0, 500.0, 1e6}, 1e-3);
  const FourthOrderProfile down = plan_fourth_order({-0.01, 0.2, 5.0, 500.0, 1e6}, 1e-3);
  EXPECT_LT((up.reference.position.samples() + down.reference.position.samples()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(FourthOrder, ShortMoveIsSnapLimited) {
  // 1 µm: never reaches the velocity or acceleration bound.
  const FourthOrderProfile p = plan_fourth_order({1e-6, 1.0, 100.0, 1e4, 1e8}, 1e-4);
  EXPECT_NEAR(p.reference.position.samples()(p.reference.length() - 1, 0), 1e-6, 1e-18);
  EXPECT_EQ(p.constant_velocity_samples, 0);
  EXPECT_LT(p.peak_velocity, 1.0);
  expect_consistent_chain(p.reference);
}

TEST(FourthOrder, RejectsBadSpecs) {
  EXPECT_TRUE(throws_invalid([] { plan_fourth_order({0.0, 1, 1, 1, 1}, 1e-3); }, "distance"));
  EXPECT_TRUE(throws_invalid([] { plan_fourth_order({1.0, -1, 1, 1, 1}, 1e-3); }, "velocity"));
  EXPECT_TRUE(throws_invalid([] { plan_fourth_order({1.0, 1, std::numeric_limits<double>::quiet_NaN(), 1, 1}, 1e-3); }, "acceleration"));
  EXPECT_TRUE(throws_invalid([] { plan_fourth_order({1.0, 1, 1, 1, 1}, 0.0); }, "sample_time_s"));
  EXPECT_TRUE(throws_invalid([] { plan_fourth_order({1e6, 1e-3, 1, 1, 1}, 1e-4); }, "distance", "10^7"));
}

}  // namespace
}  // namespace fftune
