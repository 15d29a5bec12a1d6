#include "core/trajectory/reference.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/trajectory/fourth_order.h"
#include "core/trajectory/star.h"
#include "core/trajectory/triangle.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

TEST(ReferenceFromSamples, SampledPlannedProfileReproducesItsDerivatives) {
  // Forward differences of the planner's positions are the planner's own derivatives.
  const Reference planned = plan_fourth_order({0.02, 0.3, 10.0, 1000.0, 2e6, 0.001, 0.01}, 200e-6).reference;
  const Reference sampled = reference_from_samples(planned.position.samples(), 200e-6);
  for (int order = 1; order <= 4; ++order) {
    const double scale = planned.derivative(order).samples().cwiseAbs().maxCoeff();
    EXPECT_LT((sampled.derivative(order).samples() - planned.derivative(order).samples()).cwiseAbs().maxCoeff(),
              1e-6 * scale)
        << "order " << order;
  }
}

TEST(ReferenceFromSamples, RejectsTooShortOrNonFinite) {
  EXPECT_TRUE(testing::throws_invalid([] { reference_from_samples(Eigen::MatrixXd::Zero(1, 1), 1e-3); }, "position", "2 samples"));
  EXPECT_TRUE(testing::throws_invalid([] { reference_from_samples(Eigen::MatrixXd::Constant(3, 1, std::numeric_limits<double>::infinity()), 1e-3); }, "samples"));
}

TEST(Triangle, RangeSlopeAndDelayAsSpecified) {
  // Seed 003 r2 and r3: 10 Hz, 2 µm peak to peak; r3 = r2 delayed by 0.01 s.
  const double T = 1e-4;
  const Reference r2 = triangle_reference({0.1, 2e-6, 3, 0.0, 0.02}, T);
  const Reference r3 = triangle_reference({0.1, 2e-6, 3, 0.01, 0.01}, T);
  EXPECT_NEAR(r2.position.samples().maxCoeff(), 2e-6, 1e-18);
  EXPECT_NEAR(r2.position.samples().minCoeff(), 0.0, 1e-18);
  EXPECT_NEAR(r2.velocity.samples().maxCoeff(), 2 * 2e-6 / 0.1, 1e-12);  // 2A/P
  EXPECT_NEAR(r2.velocity.samples().minCoeff(), -2 * 2e-6 / 0.1, 1e-12);
  ASSERT_EQ(r2.length(), r3.length());
  const Eigen::Index d = 100;  // 0.01 s
  EXPECT_LT((r3.position.samples().bottomRows(r2.length() - d) - r2.position.samples().topRows(r2.length() - d))
                .cwiseAbs()
                .maxCoeff(),
            1e-18);
}

TEST(Triangle, RejectsBadSpecs) {
  EXPECT_TRUE(testing::throws_invalid([] { triangle_reference({0.0, 1e-6}, 1e-4); }, "period_s"));
  EXPECT_TRUE(testing::throws_invalid([] { triangle_reference({0.1, 1e-6, 0}, 1e-4); }, "periods"));
  EXPECT_TRUE(testing::throws_invalid([] { triangle_reference({2e-4, 1e-6}, 1e-4); }, "period_s", "4 samples"));
}

TEST(Star, SpeedCornersAndSpacingAsSeed002Fig16) {
  const double T = 1.0 / 4000.0;
  const StarSpec spec;
  const Reference r = star_reference(spec, T);
  ASSERT_EQ(r.channels(), 2);
  // Starts and ends at rest at the origin.
  EXPECT_NEAR(r.position.samples().row(0).norm(), 0.0, 1e-18);
  EXPECT_NEAR(r.position.samples().row(r.length() - 1).norm(), 0.0, 1e-12);
  // Speed never above 600 µm/s.
  const Eigen::VectorXd speed = r.velocity.samples().rowwise().norm();
  EXPECT_LE(speed.maxCoeff(), spec.speed_m_s * (1 + 1e-6));
  EXPECT_GT(speed.maxCoeff(), 0.999 * spec.speed_m_s);
  // Accelerations: five outer corners at ≈ 2 v sin(72°)/T = 4.56 m/s², 30.5 ms apart; the rest
  // (inner corners and ramps) at most ≈ 0.1 m/s².
  // Outer corners: where |a| > 1 m/s² (the turn falls on one or two samples). Each turns the
  // velocity by 144°: |Δv| = 2 v sin(72°), i.e. 4.56 m/s² over one sample, and they are 30.5 ms
  // apart. Elsewhere (inner arcs, ramps) |a| stays at about 0.1 m/s².
  const Eigen::VectorXd acc = r.acceleration.samples().rowwise().norm();
  std::vector<Eigen::Index> corners;
  for (Eigen::Index k = 0; k < r.length(); ++k) {
    if (acc(k) > 1.0 && (corners.empty() || k - corners.back() > 20)) corners.push_back(k);
  }
  ASSERT_EQ(corners.size(), 5u);
  for (std::size_t i = 1; i < corners.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(corners[i] - corners[i - 1]) * T, 0.0305, 0.0005);
  }
  for (Eigen::Index k0 : corners) {
    const Eigen::Vector2d dv = (r.velocity.samples().row(k0 + 3) - r.velocity.samples().row(k0 - 3)).transpose();
    EXPECT_NEAR(dv.norm(), 2 * spec.speed_m_s * std::sin(72.0 * M_PI / 180.0), 1e-9);
  }
  for (Eigen::Index k = 0; k < r.length(); ++k) {
    bool near_corner = false;
    for (Eigen::Index k0 : corners) near_corner = near_corner || std::abs(k - k0) <= 2;
    if (!near_corner) {
      EXPECT_LT(acc(k), 0.1 * 1.05) << "at sample " << k;
    }
  }
  EXPECT_GT(acc.maxCoeff(), 0.5 * 4.56);
}

TEST(Star, RejectsArcsThatDoNotFit) {
  StarSpec spec;
  spec.inner_acceleration_m_s2 = 0.005;  // radius 72 µm: larger than the star
  EXPECT_TRUE(testing::throws_invalid([&] { star_reference(spec, 2.5e-4); }, "inner_acceleration_m_s2", "does not fit"));
}

}  // namespace
}  // namespace fftune
