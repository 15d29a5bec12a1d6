#include "core/lti/interconnect.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1e-3;

StateSpace first_order(double pole, double gain, double d = 0.0) {
  return StateSpace::discrete(Eigen::MatrixXd::Constant(1, 1, pole), Eigen::MatrixXd::Constant(1, 1, 1.0),
                              Eigen::MatrixXd::Constant(1, 1, gain), Eigen::MatrixXd::Constant(1, 1, d), kT);
}

std::complex<double> at(const StateSpace& s, std::complex<double> z) { return s.evaluate(z)(0, 0); }

TEST(Interconnect, SeriesParallelFeedbackAgreeWithAlgebraOnResponses) {
  const StateSpace g = first_order(0.9, 0.5, 0.1);
  const StateSpace k = first_order(0.5, 2.0, 0.3);
  for (std::complex<double> z : {std::complex<double>(0.3, 0.9), std::complex<double>(-0.7, 0.1), std::complex<double>(1.5, 0)}) {
    const auto G = at(g, z), K = at(k, z);
    EXPECT_LT(std::abs(at(series(g, k), z) - K * G), 1e-13);
    EXPECT_LT(std::abs(at(parallel(g, k), z) - (G + K)), 1e-13);
    EXPECT_LT(std::abs(at(feedback(g, k), z) - G / (1.0 + K * G)), 1e-13);
    EXPECT_LT(std::abs(at(feedback(g, k, +1), z) - G / (1.0 - K * G)), 1e-13);
  }
}

TEST(Interconnect, MimoFeedbackIsGTimesInverseOfIPlusKG) {
  Eigen::Matrix2d A;
  A << 0.5, 0.2, -0.1, 0.7;
  const auto G = StateSpace::discrete(A, Eigen::Matrix2d::Identity(), (Eigen::Matrix2d() << 1, 0.3, 0.2, 1).finished(),
                                      Eigen::Matrix2d::Zero(), kT);
  const auto K = StateSpace::gain((Eigen::Matrix2d() << 2.0, 0.5, 0.1, 1.0).finished(), TimeBase::discrete(kT));
  const std::complex<double> z(0.2, 0.95);
  const Eigen::Matrix2cd g = G.evaluate(z), k = K.evaluate(z);
  const Eigen::Matrix2cd expected = g * (Eigen::Matrix2cd::Identity() + k * g).inverse();
  EXPECT_LT((feedback(G, K).evaluate(z) - expected).norm(), 1e-13);
  const LoopSystems loops = loop_systems(G, K);
  const Eigen::Matrix2cd S = (Eigen::Matrix2cd::Identity() + g * k).inverse();
  EXPECT_LT((loops.sensitivity.evaluate(z) - S).norm(), 1e-13);
  EXPECT_LT((loops.complementary.evaluate(z) - S * g * k).norm(), 1e-13);
  EXPECT_LT((loops.process_sensitivity.evaluate(z) - S * g).norm(), 1e-13);
}

TEST(Interconnect, IllPosedAlgebraicLoopIsRejected) {
  const auto one = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(kT));
  const auto minus_one = StateSpace::gain(-Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(kT));
  EXPECT_TRUE(testing::throws_invalid([&] { feedback(one, minus_one); }, "feedback", "ill-posed"));
}

TEST(Interconnect, MismatchedDimensionsAndTimeBasesAreRejected) {
  const StateSpace g = first_order(0.9, 1.0);
  const auto two = StateSpace::gain(Eigen::MatrixXd::Ones(2, 2), TimeBase::discrete(kT));
  EXPECT_TRUE(testing::throws_invalid([&] { series(g, two); }, "second", "inputs"));
  const auto other = StateSpace::discrete(Eigen::MatrixXd::Ones(1, 1) * 0.5, Eigen::MatrixXd::Ones(1, 1),
                                          Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1), 2e-3);
  EXPECT_TRUE(testing::throws_invalid([&] { parallel(g, other); }, "b", "time bases differ"));
}

TEST(Interconnect, AppendIsBlockDiagonal) {
  const StateSpace a = first_order(0.9, 1.0), b = first_order(0.5, 2.0);
  const StateSpace ab = append({a, b});
  const std::complex<double> z(0.1, 0.8);
  const Eigen::MatrixXcd H = ab.evaluate(z);
  EXPECT_LT(std::abs(H(0, 0) - at(a, z)), 1e-14);
  EXPECT_LT(std::abs(H(1, 1) - at(b, z)), 1e-14);
  EXPECT_EQ(H(0, 1), 0.0);
  EXPECT_EQ(H(1, 0), 0.0);
}

}  // namespace
}  // namespace fftune
