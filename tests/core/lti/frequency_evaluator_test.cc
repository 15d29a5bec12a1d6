#include "core/lti/frequency_evaluator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <algorithm>
#include <numbers>
#include <random>

#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"

namespace fftune {
namespace {

/// A seeded random system with poles spread over the stable region (and a few outside).
StateSpace random_system(int n, int m, int p, TimeBase tb, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = normal(rng) / std::sqrt(static_cast<double>(n));
  for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(rng);
  for (Eigen::Index i = 0; i < C.size(); ++i) C.data()[i] = normal(rng);
  for (Eigen::Index i = 0; i < D.size(); ++i) D.data()[i] = normal(rng);
  if (!tb.is_discrete()) A -= 0.5 * Eigen::MatrixXd::Identity(n, n);
  return StateSpace(A, B, C, D, tb);
}

// The oracle: StateSpace::evaluate, a dense LU of (xI − A) at each point.
TEST(FrequencyEvaluator, EqualsTheDenseLuAtEveryPoint) {
  const TimeBase tbs[] = {TimeBase::discrete(1e-3), TimeBase::continuous()};
  for (const TimeBase& tb : tbs) {
    for (int n : {1, 2, 5, 30, 120}) {
      for (int mp : {1, 3}) {
        SCOPED_TRACE("n = " + std::to_string(n) + ", m = p = " + std::to_string(mp) + (tb.is_discrete() ? ", discrete" : ", continuous"));
        const StateSpace sys = random_system(n, mp, mp, tb, static_cast<unsigned>(n * 10 + mp));
        const FrequencyEvaluator g(sys);
        for (double f : {0.1, 3.0, 17.0, 120.0, 333.0, 499.0}) {
          const std::complex<double> x = tb.frequency_point(f);
          const Eigen::MatrixXcd expected = sys.evaluate(x);
          EXPECT_LT((g(x) - expected).norm(), 1e-11 * (1.0 + expected.norm())) << f << " Hz";
        }
      }
    }
  }
}

// Closed form: 0.02 (z + 0.9) / (z² − 1.9 z + 0.905) behind 50 samples of delay, on the unit circle.
TEST(FrequencyEvaluator, ADelayedPlantMatchesItsClosedForm) {
  const double T = 2e-4;
  const TimeBase tb = TimeBase::discrete(T);
  const StateSpace plant = to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.02, 0.018), Eigen::Vector3d(1, -1.9, 0.905), T));
  const FrequencyEvaluator g(series(delay_chain(50, 1, tb), plant));
  for (double f : {1.0, 40.0, 700.0, 2400.0}) {
    const std::complex<double> z = std::polar(1.0, 2.0 * std::numbers::pi * f * T);
    const std::complex<double> expected = 0.02 * (z + 0.9) / (z * z - 1.9 * z + 0.905) * std::pow(z, -50);
    EXPECT_LT(std::abs(g.at_frequency(f)(0, 0) - expected), 1e-12 * std::abs(expected)) << f << " Hz";
  }
}

TEST(FrequencyEvaluator, AStaticGainIsItsD) {
  const Eigen::MatrixXd D = (Eigen::MatrixXd(2, 1) << 2.0, -0.5).finished();
  const FrequencyEvaluator g(StateSpace::gain(D, TimeBase::discrete(1e-3)));
  EXPECT_EQ(g(std::complex<double>(0.3, 0.2)), D.cast<std::complex<double>>());
}

TEST(FrequencyEvaluator, AtAPoleTheResponseIsNotFinite) {
  // 1/(z − 1) at z = 1, and an integrator 1/s at s = 0: as StateSpace::evaluate.
  const FrequencyEvaluator discrete(StateSpace::discrete(Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                                         Eigen::MatrixXd::Zero(1, 1), 1e-3));
  EXPECT_FALSE(std::isfinite(std::abs(discrete(1.0)(0, 0))));
  const StateSpace integrators = series(StateSpace::continuous(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                                               Eigen::MatrixXd::Zero(1, 1)),
                                        StateSpace::continuous(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                                               Eigen::MatrixXd::Zero(1, 1)));
  EXPECT_FALSE(FrequencyEvaluator(integrators)(0.0).allFinite());
  // Next to the pole it is finite and right: 1/s² at s = j 10⁻³.
  EXPECT_LT(std::abs(FrequencyEvaluator(integrators)(std::complex<double>(0.0, 1e-3))(0, 0) - (-1e6)), 1e-3);
}

// A badly scaled realization (states scaled by 10^{±6}): the same response as the LU.
TEST(FrequencyEvaluator, ABadlyScaledRealizationMatchesTheDenseLu) {
  const StateSpace sys = random_system(12, 2, 2, TimeBase::discrete(1e-3), 7);
  Eigen::VectorXd s(12);
  for (int i = 0; i < 12; ++i) s(i) = std::pow(10.0, -6.0 + i);
  const Eigen::MatrixXd S = s.asDiagonal(), Si = s.cwiseInverse().asDiagonal();
  const StateSpace scaled(Si * sys.A() * S, Si * sys.B(), sys.C() * S, sys.D(), sys.time_base());
  const FrequencyEvaluator g(scaled);
  for (double f : {0.5, 50.0, 450.0}) {
    const Eigen::MatrixXcd expected = sys.evaluate(sys.time_base().frequency_point(f));
    EXPECT_LT((g.at_frequency(f) - expected).norm(), 1e-8 * expected.norm()) << f << " Hz";
  }
}

// bristow-pkm's feedforward process S P (3 × 3, 29 states): its entries span many decades. Reduced
// to Hessenberg form without balancing first, the response was 16 % off at 488 Hz.
TEST(FrequencyEvaluator, AWideRangeMimoLoopMatchesTheDenseLu) {
  const AxisModel axis = bristow_pkm();
  const StateSpace sp = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const FrequencyEvaluator g(sp);
  double worst = 0.0;
  for (int b = 1; b <= 500; ++b) {
    const double f = b * 0.998 * sp.time_base().nyquist_hz() / 500;
    const Eigen::MatrixXcd expected = sp.evaluate(sp.time_base().frequency_point(f));
    worst = std::max(worst, (g.at_frequency(f) - expected).norm() / expected.norm());
  }
  EXPECT_LT(worst, 1e-9);
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

}  // namespace
}  // namespace fftune
