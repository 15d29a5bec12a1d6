#include "core/lti/state_space.h"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;

StateSpace two_by_two() {
  Eigen::Matrix2d A;
  A << 0.5, 0.1, 0.0, 0.8;
  Eigen::Matrix2d B;
  B << 1.0, 0.0, 0.5, 1.0;
  Eigen::Matrix2d C;
  C << 1.0, 0.2, 0.0, 1.0;
  Eigen::Matrix2d D = Eigen::Matrix2d::Zero();
  return StateSpace::discrete(A, B, C, D, 1e-3);
}

TEST(StateSpace, FrequencyResponseEqualsResolventFormula) {
  const StateSpace G = two_by_two();
  const double f = 77.0;
  const std::complex<double> z = std::exp(std::complex<double>(0, 2 * std::numbers::pi * f * 1e-3));
  // Closed-form inverse of the upper-triangular (zI − A).
  Eigen::Matrix2cd inv;
  const std::complex<double> a = z - 0.5, d = z - 0.8;
  inv << 1.0 / a, 0.1 / (a * d), 0.0, 1.0 / d;
  const Eigen::Matrix2cd expected = G.C().cast<std::complex<double>>() * inv * G.B().cast<std::complex<double>>();
  const auto H = G.frequency_response(Eigen::VectorXd::Constant(1, f));
  EXPECT_LT((H[0] - expected).norm(), 1e-13);
}

TEST(StateSpace, PolesStabilityDcGain) {
  const StateSpace G = two_by_two();
  const Eigen::VectorXcd p = G.poles();
  EXPECT_TRUE(testing::same_roots(p, (Eigen::VectorXcd(2) << 0.5, 0.8).finished(), 1e-14));
  EXPECT_TRUE(G.is_stable());
  const Eigen::Matrix2d expected = G.C() * (Eigen::Matrix2d::Identity() - G.A()).inverse() * G.B();
  EXPECT_LT((G.dc_gain() - expected).norm(), 1e-13);
}

TEST(StateSpace, DcGainOfIntegratorIsInfinite) {
  const auto I = StateSpace::discrete(Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                      Eigen::MatrixXd::Zero(1, 1), 1e-3);
  EXPECT_TRUE(std::isinf(I.dc_gain()(0, 0)));
  EXPECT_FALSE(I.is_stable());
}

TEST(StateSpace, RelativeDegreesFromMarkovParameters) {
  // Output 0 sees u through one state (degree 1), output 1 through a chain of two (degree 2).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(2, 1) = 1.0;
  Eigen::MatrixXd B(3, 2);
  B << 1, 0, 0, 1, 0, 0;
  Eigen::MatrixXd C(2, 3);
  C << 1, 0, 0, 0, 0, 1;
  const auto G = StateSpace::discrete(A, B, C, Eigen::MatrixXd::Zero(2, 2), 1e-3);
  EXPECT_EQ(G.relative_degrees(), (Eigen::VectorXi(2) << 1, 2).finished());
  EXPECT_EQ(G.markov_parameter(2), C * A * B);
}

TEST(StateSpace, RejectsInconsistentShapes) {
  EXPECT_TRUE(throws_invalid(
      [] { StateSpace::discrete(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
                                Eigen::MatrixXd::Zero(1, 1), 1e-3); },
      "A", "square"));
  EXPECT_TRUE(throws_invalid(
      [] { StateSpace::discrete(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(1, 2),
                                Eigen::MatrixXd::Zero(1, 1), 1e-3); },
      "B", "2 rows"));
  EXPECT_TRUE(throws_invalid(
      [] { StateSpace::discrete(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(1, 2),
                                Eigen::MatrixXd::Zero(2, 1), 1e-3); },
      "D", "1x1"));
}

TEST(StateSpace, RejectsNonFiniteEntries) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 1);
  A(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(throws_invalid(
      [&] { StateSpace::discrete(A, Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), 1e-3); },
      "A", "not finite"));
}

}  // namespace
}  // namespace fftune
