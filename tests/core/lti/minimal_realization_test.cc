#include "core/lti/minimal_realization.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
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

}  // namespace
}  // namespace fftune
