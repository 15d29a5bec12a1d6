#include "core/lti/transfer_function.h"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>

#include "core/lti/zpk.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;

TEST(TransferFunction, FrequencyResponseEqualsDirectEvaluation) {
  // G(z) = (0.5 z + 0.2)/(z² − 1.2 z + 0.5) at T = 1 ms, evaluated by hand at z = e^{j2πfT}.
  const double T = 1e-3;
  const auto G = TransferFunction::discrete(Eigen::Vector2d(0.5, 0.2), Eigen::Vector3d(1, -1.2, 0.5), T);
  Eigen::VectorXd f(3);
  f << 1.0, 123.0, 499.0;
  const Eigen::VectorXcd H = G.frequency_response(f);
  for (int i = 0; i < 3; ++i) {
    const std::complex<double> z = std::exp(std::complex<double>(0, 2 * std::numbers::pi * f(i) * T));
    const std::complex<double> expected = (0.5 * z + 0.2) / (z * z - 1.2 * z + 0.5);
    EXPECT_LT(std::abs(H(i) - expected), 1e-14 * std::abs(expected));
  }
}

TEST(TransferFunction, ContinuousDelayIsExactInFrequencyResponse) {
  const auto G = TransferFunction::continuous(Eigen::VectorXd::Ones(1), Eigen::Vector2d(1, 10), 2e-3);
  const Eigen::VectorXcd H = G.frequency_response(Eigen::VectorXd::Constant(1, 50.0));
  const std::complex<double> s(0, 2 * std::numbers::pi * 50.0);
  const std::complex<double> expected = std::exp(-s * 2e-3) / (s + 10.0);
  EXPECT_LT(std::abs(H(0) - expected), 1e-14);
}

TEST(TransferFunction, PolesZerosRelativeDegreeDcGain) {
  const auto G = TransferFunction::discrete(Eigen::Vector2d(1, -0.5), Eigen::Vector3d(1, -1.5, 0.56), 0.01);
  EXPECT_EQ(G.relative_degree(), 1);
  EXPECT_TRUE(G.is_stable());  // poles 0.8, 0.7
  EXPECT_NEAR(G.dc_gain(), 0.5 / 0.06, 1e-12);
  const auto integrator = TransferFunction::discrete(Eigen::VectorXd::Ones(1), Eigen::Vector2d(1, -1), 0.01);
  EXPECT_TRUE(std::isinf(integrator.dc_gain()));
  EXPECT_FALSE(integrator.is_stable());
}

TEST(TransferFunction, RejectsLeadingZeroDenominator) {
  EXPECT_TRUE(throws_invalid([] { TransferFunction::discrete(Eigen::VectorXd::Ones(1), Eigen::Vector2d(0, 1), 0.01); },
                             "den", "leading coefficient"));
}

TEST(TransferFunction, RejectsNonFiniteCoefficients) {
  EXPECT_TRUE(throws_invalid(
      [] { TransferFunction::discrete(Eigen::Vector2d(1, std::numeric_limits<double>::infinity()), Eigen::Vector2d(1, 1), 0.01); }, "num", "not finite"));
}

TEST(TransferFunction, RejectsBadSampleTimeAndEmptyVectors) {
  EXPECT_TRUE(throws_invalid([] { TransferFunction::discrete(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), 0.0); },
                             "sample_time_s"));
  EXPECT_TRUE(throws_invalid([] { TransferFunction::discrete(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), -1e-3); },
                             "sample_time_s"));
  EXPECT_TRUE(throws_invalid([] { TransferFunction::discrete(Eigen::VectorXd(0), Eigen::VectorXd::Ones(1), 1e-3); }, "num"));
}

TEST(TransferFunction, RejectsDelayOnDiscreteSystem) {
  EXPECT_TRUE(throws_invalid(
      [] { TransferFunction(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1), TimeBase::discrete(1e-3), 1e-3); },
      "input_delay_s"));
}

TEST(Zpk, EvaluatesFactoredForm) {
  Eigen::VectorXcd z(1), p(2);
  z << 0.5;
  p << std::complex<double>(0.3, 0.4), std::complex<double>(0.3, -0.4);
  const Zpk G(z, p, 2.0, TimeBase::discrete(1e-3));
  const std::complex<double> x(0.1, 0.9);
  EXPECT_LT(std::abs(G.evaluate(x) - 2.0 * (x - 0.5) / ((x - p(0)) * (x - p(1)))), 1e-14);
  EXPECT_EQ(G.relative_degree(), 1);
  EXPECT_TRUE(G.is_stable());
  EXPECT_NEAR(G.dc_gain(), 2.0 * 0.5 / std::norm(1.0 - p(0)), 1e-14);
}

}  // namespace
}  // namespace fftune
