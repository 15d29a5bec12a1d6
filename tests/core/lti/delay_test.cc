#include "core/lti/delay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

constexpr double kT = 2e-4;
const TimeBase kTb = TimeBase::discrete(kT);

Eigen::VectorXd grid() { return (Eigen::VectorXd(6) << 1.0, 30.0, 200.0, 900.0, 1800.0, 2450.0).finished(); }

/// e^{-j 2π f k T}: z^{-k} on the unit circle.
std::complex<double> delay_response(double f_hz, int k) { return std::polar(1.0, -2.0 * std::numbers::pi * f_hz * k * kT); }

StateSpace second_order() {
  return to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.02, 0.018), Eigen::Vector3d(1, -1.9, 0.905), kT));
}

TEST(DelayChain, IsZToTheMinusKOnEveryChannel) {
  const StateSpace d = delay_chain(5, 2, kTb);
  ASSERT_EQ(d.states(), 10);
  const Eigen::VectorXd f = grid();
  const auto responses = d.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const Eigen::MatrixXcd expected = Eigen::MatrixXcd::Identity(2, 2) * delay_response(f(i), 5);
    EXPECT_LT((responses[static_cast<std::size_t>(i)] - expected).norm(), 1e-14) << f(i) << " Hz";
  }
}

TEST(DelayChain, NoSamplesIsTheIdentity) {
  const StateSpace d = delay_chain(0, 3, kTb);
  EXPECT_EQ(d.states(), 0);
  EXPECT_EQ(d.D(), Eigen::MatrixXd::Identity(3, 3));
}

TEST(DelayChain, RefusesBadArguments) {
  EXPECT_TRUE(testing::throws_invalid([] { delay_chain(-1, 1, kTb); }, "samples", ">= 0"));
  EXPECT_TRUE(testing::throws_invalid([] { delay_chain(2, 0, kTb); }, "channels", ">= 1"));
  EXPECT_TRUE(testing::throws_invalid([] { delay_chain(2, 1, TimeBase::continuous()); }, "time_base", "discrete"));
}

// rest(z) = z^k G(z), checked on the unit circle against G's own response.
void expect_factor(const StateSpace& G, int k, int rest_states) {
  const DelayFactor d = factor_delay(G);
  EXPECT_EQ(d.samples, k);
  EXPECT_EQ(d.rest.states(), rest_states);
  const Eigen::VectorXd f = grid();
  const Eigen::VectorXcd g = G.frequency_response_siso(f), r = d.rest.frequency_response_siso(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) EXPECT_LT(std::abs(r(i) * delay_response(f(i), k) - g(i)), 1e-13 * std::abs(g(i))) << f(i);
}

TEST(FactorDelay, FindsAnInputDelay) {
  expect_factor(series(delay_chain(7, 1, kTb), second_order()), 7, 2);
}

TEST(FactorDelay, FindsAnOutputDelay) {
  expect_factor(series(second_order(), delay_chain(4, 1, kTb)), 4, 2);
}

TEST(FactorDelay, FindsDelaysOnBothSidesWithTheStatesPermuted) {
  const StateSpace G = series(series(delay_chain(3, 1, kTb), second_order()), delay_chain(2, 1, kTb));
  // Reverse the state order: x → P x with P the exchange matrix.
  const int n = G.states();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n).rowwise().reverse();
  expect_factor(StateSpace(P * G.A() * P, P * G.B(), G.C() * P, G.D(), kTb), 5, 2);
}

TEST(FactorDelay, TheRelativeDegreeOfTheDynamicsIsNotADelay) {
  // 0.02 (z + 0.9) / (z² − 1.9 z + 0.905) in companion form: relative degree 1, but no state is a
  // pure shift (the input state's row of A is not zero).
  expect_factor(second_order(), 0, 2);
}

TEST(FactorDelay, APureDelayLeavesAStaticGain) {
  const StateSpace G = series(delay_chain(6, 1, kTb), StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, -2.5), kTb));
  const DelayFactor d = factor_delay(G);
  EXPECT_EQ(d.samples, 6);
  EXPECT_EQ(d.rest.states(), 0);
  EXPECT_EQ(d.rest.D()(0, 0), -2.5);
}

TEST(FactorDelay, ADelayMixedByAChangeOfCoordinatesIsNotFound) {
  const StateSpace G = series(delay_chain(3, 1, kTb), second_order());
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(5, 5);
  const double c = std::cos(0.3), s = std::sin(0.3);
  Q(0, 0) = c, Q(0, 1) = -s, Q(1, 0) = s, Q(1, 1) = c;  // rotates the first two shift states into each other
  const DelayFactor d = factor_delay(StateSpace(Q.transpose() * G.A() * Q, Q.transpose() * G.B(), G.C() * Q, G.D(), kTb));
  EXPECT_EQ(d.samples, 0);
  EXPECT_EQ(d.rest.states(), 5);
}

TEST(FactorDelay, RefusesMimoAndContinuousSystems) {
  EXPECT_TRUE(testing::throws_invalid([] { factor_delay(delay_chain(2, 2, kTb)); }, "system", "SISO"));
  EXPECT_TRUE(testing::throws_invalid(
      [] { factor_delay(StateSpace::continuous(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1))); },
      "system", "discrete"));
}

}  // namespace
}  // namespace fftune
