#include "core/ff/basis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <complex>

#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kT = 2e-4;

// Seed 000 Table II, trajectory one: at rest (position 0) before and after the move.
Reference trajectory_one() { return plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, kT).reference; }

const std::vector<BasisTerm> kAllTerms{BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};

// Hand-written oracle: w repeatedly backward-differenced, D w[k] = (w[k] − w[k−1]) / T, w[−1] = 0.
Eigen::VectorXd backward_differences(Eigen::VectorXd w, int order, double T) {
  for (int o = 0; o < order; ++o) {
    Eigen::VectorXd next(w.size());
    double previous = 0.0;
    for (Eigen::Index k = 0; k < w.size(); ++k) {
      next(k) = (w(k) - previous) / T;
      previous = w(k);
    }
    w = next;
  }
  return w;
}

// Hand-written oracle: x delayed by s samples, zeros at the start.
Eigen::VectorXd delayed(const Eigen::VectorXd& x, int s) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.size());
  for (Eigen::Index k = s; k < x.size(); ++k) y(k) = x(k - s);
  return y;
}

// Binomial coefficient C(n, k).
double choose(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

TEST(BasisTest, PlannedColumnsAreTheReferenceDerivatives) {
  const Reference r = trajectory_one();
  const BasisSpec spec{kAllTerms, BasisAlignment::kPlanned};
  const Eigen::MatrixXd A = basis_regressor(r, spec, 0);
  ASSERT_EQ(A.rows(), r.length());
  ASSERT_EQ(A.cols(), 4);
  // Exact copies: column c is the planner's derivative of order c + 1.
  EXPECT_EQ(A.col(0), r.velocity.channel(0));
  EXPECT_EQ(A.col(1), r.acceleration.channel(0));
  EXPECT_EQ(A.col(2), r.jerk.channel(0));
  EXPECT_EQ(A.col(3), r.snap.channel(0));

  // The column order follows the spec, not the derivative order.
  const Eigen::MatrixXd B = basis_regressor(r, {{BasisTerm::kSnap, BasisTerm::kVelocity}, BasisAlignment::kPlanned}, 0);
  ASSERT_EQ(B.cols(), 2);
  EXPECT_EQ(B.col(0), r.snap.channel(0));
  EXPECT_EQ(B.col(1), r.velocity.channel(0));
}

TEST(BasisTest, BackwardDifferenceColumnsAreDelayedDerivativesAndDifferencesOfThePosition) {
  // Seed 001 eq. 6 against the integration chain of seed 000 Fig. 5: ψ_i(z^{-1}) r = z^{-i} d^{(i)},
  // and ψ_i(z^{-1}) r = ((1 − z^{-1})/T)^i r (the reference starts at rest at 0).
  const Reference r = trajectory_one();
  const BasisSpec spec{kAllTerms, BasisAlignment::kBackwardDifference};
  const Eigen::MatrixXd A = basis_regressor(r, spec, 0);
  ASSERT_EQ(A.cols(), 4);
  const Eigen::VectorXd p = r.position.channel(0);
  for (int order = 1; order <= 4; ++order) {
    const Eigen::VectorXd col = A.col(order - 1);
    const Eigen::VectorXd d = r.derivative(order).channel(0);
    const double scale = d.cwiseAbs().maxCoeff();
    EXPECT_EQ(col, delayed(d, order)) << "order " << order;
    // The differences of the stored position carry its rounding amplified by 2^i / T^i (about
    // 1e-8 of the snap's peak); 1e-6 of the peak is still far below one sample of misalignment
    // (which would be an error of order 1).
    EXPECT_LT((col - backward_differences(p, order, kT)).cwiseAbs().maxCoeff(), 1e-6 * scale) << "order " << order;
    // ... and differs from the planned (undelayed) derivative by far more than that: the alignment
    // matters (by about T·max|d^{(i+1)}| per sample of delay: 10 % of the peak for velocity).
    EXPECT_GT((col - d).cwiseAbs().maxCoeff(), 1e-3 * scale) << "order " << order;
  }
}

TEST(BasisTest, BackwardDifferenceBasisOfAnArbitrarySignalEqualsTheDifferenceLoop) {
  const Eigen::VectorXd w = seeded_normal(300, 1, 11);
  const Eigen::MatrixXd Psi = backward_difference_basis(w, {BasisTerm::kJerk, BasisTerm::kVelocity, BasisTerm::kSnap}, 1e-3);
  ASSERT_EQ(Psi.rows(), 300);
  ASSERT_EQ(Psi.cols(), 3);
  const std::vector<int> orders{3, 1, 4};
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd expected = backward_differences(w, orders[static_cast<std::size_t>(c)], 1e-3);
    EXPECT_LE((Psi.col(c) - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff()) << "column " << c;
  }
}

TEST(BasisTest, BasisSystemImpulseResponseIsTheSumOfScaledBinomialDifferences) {
  // C_ff(z) = Σ θ_i ((1 − z^{-1})/T)^i: the k-th impulse-response sample is
  // Σ_i θ_i (−1)^k C(i, k) / T^i, and zero for k > 4 (a FIR).
  const std::vector<BasisTerm> terms{BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};
  const Eigen::Vector3d theta(25.0, 0.01, 2.16e-6);
  const StateSpace sys = basis_system(terms, theta, kT);
  ASSERT_TRUE(sys.is_siso());
  EXPECT_TRUE(sys.time_base().is_discrete());
  for (int k = 0; k <= 7; ++k) {
    double expected = 0.0;
    for (int t = 0; t < 3; ++t) {
      const int order = static_cast<int>(terms[static_cast<std::size_t>(t)]);
      if (k <= order) expected += theta(t) * (k % 2 ? -1.0 : 1.0) * choose(order, k) / std::pow(kT, order);
    }
    const double h = sys.markov_parameter(k)(0, 0);
    EXPECT_NEAR(h, expected, 1e-10 * 2.16e-6 / std::pow(kT, 4)) << "k = " << k;
  }
}

TEST(BasisTest, BasisSystemFrequencyResponseIsTheClosedFormWithZeroStaticGain) {
  const Eigen::Vector4d theta(3.0, 25.0, 0.01, 2.16e-6);
  const StateSpace sys = basis_system(kAllTerms, theta, kT);
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(40, 0.5, 2400.0);  // Hz, below Nyquist 2500 Hz
  const Eigen::VectorXcd H = sys.frequency_response_siso(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> psi1 = (1.0 - std::polar(1.0, -2.0 * M_PI * f(i) * kT)) / kT;
    std::complex<double> expected = 0.0;
    for (int order = 1; order <= 4; ++order) expected += theta(order - 1) * std::pow(psi1, order);
    // At 0.5 Hz, |H| ≈ 250 is what is left of D = 3.2·10⁹ (the snap term's 2.16·10⁻⁶ / T⁴) after
    // cancellation: the rounding floor there is about ε |D| / |H| ≈ 1.4·10⁻⁹ relative.
    EXPECT_LT(std::abs(H(i) - expected), 1e-8 * std::abs(expected)) << f(i) << " Hz";
  }
  // Seed 001 eq. 7: every ψ_i vanishes at z = 1.
  EXPECT_NEAR(sys.dc_gain()(0, 0), 0.0, 1e-9 * 2.16e-6 / std::pow(kT, 4));
  EXPECT_NEAR(std::abs(sys.evaluate(1.0)(0, 0)), 0.0, 1e-9 * 2.16e-6 / std::pow(kT, 4));
}

TEST(BasisTest, BasisSystemRunOnThePositionReproducesTheBackwardDifferenceRegressor) {
  // Filtering r through C_ff must give Ψ θ, the feedforward the fit predicts.
  const Reference r = trajectory_one();
  const std::vector<BasisTerm> terms{BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};
  const Eigen::Vector3d theta(25.0, 0.01, 2.16e-6);
  const Eigen::VectorXd expected = basis_regressor(r, {terms, BasisAlignment::kBackwardDifference}, 0) * theta;
  const Eigen::VectorXd u = filter_causal(basis_system(terms, theta, kT), r.position).channel(0);
  EXPECT_LT((u - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff());
}

TEST(BasisTest, BasisSystemWithOnlyLowOrdersHasNoSpuriousStatesAndZeroCoefficientsGiveZero) {
  // Velocity alone: (1 − z^{-1})/T, one state.
  const StateSpace v = basis_system({BasisTerm::kVelocity}, Eigen::VectorXd::Constant(1, 2.0), 0.5);
  EXPECT_EQ(v.states(), 1);
  EXPECT_NEAR(v.markov_parameter(0)(0, 0), 4.0, 1e-12);
  EXPECT_NEAR(v.markov_parameter(1)(0, 0), -4.0, 1e-12);
  EXPECT_NEAR(v.markov_parameter(2)(0, 0), 0.0, 1e-12);
  const StateSpace zero = basis_system({BasisTerm::kAcceleration, BasisTerm::kSnap}, Eigen::Vector2d::Zero(), kT);
  for (int k = 0; k <= 5; ++k) EXPECT_EQ(zero.markov_parameter(k)(0, 0), 0.0);
}

TEST(BasisTest, CoefficientUnitsAreInputTimesSecondsToTheOrderPerOutput) {
  EXPECT_EQ(coefficient_unit(BasisTerm::kVelocity, "N", "m"), "N s/m");
  EXPECT_EQ(coefficient_unit(BasisTerm::kAcceleration, "N", "m"), "N s²/m");
  EXPECT_EQ(coefficient_unit(BasisTerm::kSnap, "V", "m"), "V s⁴/m");
  EXPECT_EQ(coefficient_unit(BasisTerm::kPosition, "V", "m"), "V/m");
  EXPECT_EQ(coefficient_unit(BasisTerm::kJerk, "N", "m"), "N s³/m");
  EXPECT_EQ(coefficient_unit(BasisTerm::kSnap, "V", "rad"), "V s⁴/rad");
  EXPECT_EQ(to_string(BasisTerm::kVelocity), "velocity");
  EXPECT_EQ(to_string(BasisTerm::kAcceleration), "acceleration");
  EXPECT_EQ(to_string(BasisTerm::kJerk), "jerk");
  EXPECT_EQ(to_string(BasisTerm::kSnap), "snap");
  EXPECT_EQ(to_string(BasisAlignment::kPlanned), "planned");
  EXPECT_EQ(to_string(BasisAlignment::kBackwardDifference), "backward_difference");
}

TEST(BasisTest, ValidateNamesTheFieldForAnEmptyOrRepeatedTermList) {
  EXPECT_TRUE(testing::throws_invalid([] { validate(BasisSpec{{}, BasisAlignment::kPlanned}, "basis.terms"); }, "basis.terms",
                                      "no terms"));
  EXPECT_TRUE(testing::throws_invalid(
      [] { validate(BasisSpec{{BasisTerm::kJerk, BasisTerm::kSnap, BasisTerm::kJerk}, BasisAlignment::kPlanned}, "params.basis"); },
      "params.basis", "'jerk' appears twice"));
  EXPECT_NO_THROW(validate(BasisSpec{}, "basis"));
}

TEST(BasisTest, RegressorAndSystemRejectBadArguments) {
  const Reference r = trajectory_one();
  EXPECT_TRUE(testing::throws_invalid([&] { basis_regressor(r, BasisSpec{{}, BasisAlignment::kPlanned}, 0); }, "basis"));
  EXPECT_TRUE(testing::throws_invalid(
      [&] { basis_regressor(r, BasisSpec{{BasisTerm::kSnap, BasisTerm::kSnap}, BasisAlignment::kBackwardDifference}, 0); }, "basis",
      "twice"));
  EXPECT_TRUE(testing::throws_invalid([&] { basis_regressor(r, BasisSpec{}, 1); }, "channel", "1-channel"));
  EXPECT_TRUE(testing::throws_invalid([&] { basis_regressor(r, BasisSpec{}, -1); }, "channel"));
  EXPECT_TRUE(testing::throws_invalid([] { basis_system(kAllTerms, Eigen::Vector3d(1, 2, 3), kT); }, "coefficients", "expected 4"));
  EXPECT_TRUE(testing::throws_invalid([] { basis_system({BasisTerm::kSnap}, Eigen::VectorXd::Constant(1, kNaN), kT); },
                                      "coefficients", "not finite"));
  EXPECT_TRUE(testing::throws_invalid([] { basis_system({BasisTerm::kSnap}, Eigen::VectorXd::Ones(1), 0.0); }, "sample_time_s"));
  EXPECT_TRUE(testing::throws_invalid([] { backward_difference_basis(Eigen::VectorXd::Ones(5), kAllTerms, -1.0); }, "sample_time_s"));
  EXPECT_TRUE(testing::throws_invalid(
      [] { backward_difference_basis(Eigen::VectorXd::Constant(5, kInf), kAllTerms, kT); }, "signal", "not finite"));
}

}  // namespace
}  // namespace fftune
