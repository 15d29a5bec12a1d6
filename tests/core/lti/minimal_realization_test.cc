#include "core/lti/minimal_realization.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/transmission_zeros.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

TEST(MinimalRealization, RemovesDuplicatedModesOfAnEntryWiseRealization) {
  // Column [1/(z − 0.5); 2/(z − 0.5)] realized entry by entry has 2 states; minimal: 1.
  const TimeBase tb = TimeBase::discrete(1e-3);
  const StateSpace g1 = to_state_space(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd::Constant(1, 0.5), 1.0, tb));
  const StateSpace g2 = to_state_space(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd::Constant(1, 0.5), 2.0, tb));
  const StateSpace stacked = series(StateSpace::gain(Eigen::Vector2d(1, 1), tb), append({g1, g2}));  // 1 input, 2 outputs
  ASSERT_EQ(stacked.states(), 2);
  const StateSpace m = minimal_realization(stacked);
  EXPECT_EQ(m.states(), 1);
  for (std::complex<double> z : {std::complex<double>(0.1, 0.9), std::complex<double>(2.0, 0.0)}) {
    EXPECT_LT((m.evaluate(z) - stacked.evaluate(z)).norm(), 1e-12);
  }
}

TEST(MinimalRealization, RemovesAHiddenUnstableModeAndItsFakeZero) {
  // P = (z − 2)/(z − 2) · 1/(z − 0.5): the cancelled pair at 2 is an uncontrollable-and-unobservable
  // mode in a series realization; a minimal realization has no zero at 2.
  const TimeBase tb = TimeBase::discrete(1e-3);
  const StateSpace a = to_state_space(Zpk(Eigen::VectorXcd::Constant(1, 2.0), Eigen::VectorXcd::Constant(1, 0.3), 1.0, tb));
  const StateSpace b = to_state_space(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd::Constant(1, 2.0), 1.0, tb));
  // a then b: the pole of b at 2 is cancelled by the zero of a at 2 → unobservable? (z−2) then 1/(z−2):
  const StateSpace s = series(a, b);
  ASSERT_EQ(s.states(), 2);
  const StateSpace m = minimal_realization(s);
  EXPECT_EQ(m.states(), 1);
  EXPECT_NEAR(m.poles()(0).real(), 0.3, 1e-10);
  EXPECT_EQ(transmission_zeros(m).size(), 0);
}

// The delay is kept out of the projections: its poles stay at exactly 0 and no state is lost.
// Before, a second-order plant behind 197 samples of delay came back with 198 of its 199 states
// (a rank decision in the Krylov basis) and to_zpk of it had lost the zero at −0.9; behind 50
// samples the "poles at 0" came out on a ring of radius 0.45 (ε^{1/50}).
TEST(MinimalRealization, KeepsALongDelayExact) {
  const TimeBase tb = TimeBase::discrete(2e-4);
  const StateSpace plant = to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.02, 0.018), Eigen::Vector3d(1, -1.9, 0.905), tb.sample_time_s()));
  for (int k : {1, 7, 50, 197}) {
    SCOPED_TRACE("k = " + std::to_string(k));
    const StateSpace m = minimal_realization(series(delay_chain(k, 1, tb), plant));
    ASSERT_EQ(m.states(), k + 2);
    const Zpk z = to_zpk(m);
    int at_origin = 0;
    for (Eigen::Index i = 0; i < z.poles().size(); ++i) at_origin += z.poles()(i) == 0.0 ? 1 : 0;
    EXPECT_EQ(at_origin, k);
    ASSERT_EQ(z.zeros().size(), 1);
    EXPECT_NEAR(z.zeros()(0).real(), -0.9, 1e-12);
    EXPECT_NEAR(z.gain(), 0.02, 1e-15);
  }
}

// A zero of the plant at z = 0 cancels one delay pole: z/(z − 0.5) · z^{-3} = 1/(z²(z − 0.5)).
TEST(MinimalRealization, AZeroAtTheOriginCancelsOneDelayPole) {
  const TimeBase tb = TimeBase::discrete(1e-3);
  const StateSpace plant = to_state_space(TransferFunction::discrete(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(1.0, -0.5), 1e-3));
  const StateSpace delayed = series(delay_chain(3, 1, tb), plant);
  ASSERT_EQ(delayed.states(), 4);
  const StateSpace m = minimal_realization(delayed);
  EXPECT_EQ(m.states(), 3);
  for (std::complex<double> z : {std::complex<double>(0.1, 0.9), std::complex<double>(2.0, 0.0), std::complex<double>(-0.7, 0.2)}) {
    const std::complex<double> expected = 1.0 / (z * z * (z - 0.5));
    EXPECT_LT(std::abs(m.evaluate(z)(0, 0) - expected), 1e-12 * std::abs(expected));
  }
  EXPECT_EQ(factor_delay(m).samples, 2);
}


// A heavy stage sampled fast: the non-collocated double mass of 1000 kg (300 kg load, mode at
// 2 kHz, ζ 0.02) at T = 50 µs has ‖B‖ of ZOH ~ 1e-9 and first Markov parameter ~ 1e-12. Every
// state is controllable and observable; thresholds relative to max(‖A‖, ‖B‖, ‖C‖, 1) once
// returned the zero system (issue 18: such a plant typed as "tf" became G = 0).
TEST(MinimalRealization, KeepsEveryStateOfABadlyScaledPlant) {
  const double M = 1000.0, m2 = 300.0, m1 = M - m2, wr = 2 * M_PI * 2000.0, zeta = 0.02, T = 50e-6;
  const double k = wr * wr * m1 * m2 / M, c = 2 * zeta * wr * m1 * m2 / M;
  const auto G = TransferFunction::continuous(Eigen::Vector2d(c, k), (Eigen::VectorXd(5) << m1 * m2, c * M, k * M, 0, 0).finished());
  const StateSpace d = discretize_zoh(to_state_space(G), T);
  for (const StateSpace& scaled : {d, StateSpace(d.A(), 1e-6 * d.B(), d.C(), d.D(), d.time_base())}) {
    const StateSpace m = minimal_realization(scaled);
    ASSERT_EQ(m.states(), 4);
    for (double f : {1.0, 300.0, 2000.0, 9000.0}) {
      const std::complex<double> z = d.time_base().frequency_point(f);
      const std::complex<double> expected = scaled.evaluate(z)(0, 0);
      EXPECT_LT(std::abs(m.evaluate(z)(0, 0) - expected), 1e-9 * std::abs(expected)) << f << " Hz";
    }
  }
}

}  // namespace
}  // namespace fftune
