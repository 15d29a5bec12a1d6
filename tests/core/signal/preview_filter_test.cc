#include "core/signal/preview_filter.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/signal/filter.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1e-3;

/// G = 0.4 (z − 0.5)/((z − 0.8)(z − 0.3)), three samples of preview.
PreviewFilter filter_of(bool from_state_space) {
  const Zpk g(Eigen::VectorXcd::Constant(1, 0.5), (Eigen::VectorXcd(2) << 0.8, 0.3).finished(), 0.4, TimeBase::discrete(kT));
  return from_state_space ? PreviewFilter(to_state_space(g), 3) : PreviewFilter(g, 3);
}

/// A ramp to 2 that then rests there.
Signal ramp_to_rest() {
  Eigen::VectorXd x(100);
  for (Eigen::Index k = 0; k < x.size(); ++k) x(k) = std::min(2.0, 0.1 * static_cast<double>(k));
  return Signal(x, kT);
}

// The oracles, written out. Held: extend u by p samples of its last value, filter causally with
// G from zero state, drop the first p samples. Zero: filter u, shift forward, the last p zero.
Signal by_hand(const PreviewFilter& F, const Signal& u, bool hold) {
  const Eigen::Index N = u.length(), p = F.preview_steps();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(N + p);
  x.head(N) = u.channel(0);
  if (hold) x.tail(p).setConstant(u.samples()(N - 1, 0));
  Eigen::VectorXd y = filter_causal(F.realization(), Signal(x, kT)).channel(0).tail(N);
  if (!hold) y.tail(p).setZero();
  return Signal(y, kT);
}

TEST(PreviewFilter, AppliesWithEitherExtensionAsTheOracleDoes) {
  for (bool from_ss : {false, true}) {
    const PreviewFilter F = filter_of(from_ss);
    const Signal u = ramp_to_rest();
    for (bool hold : {false, true}) {
      const Signal y = F.apply(u, hold ? SignalExtension::kHoldLast : SignalExtension::kZero);
      EXPECT_LT((y.samples() - by_hand(F, u, hold).samples()).cwiseAbs().maxCoeff(), 1e-14) << from_ss << hold;
    }
    // At rest, held: y settles to G(1)·2 = 0.4·0.5/(0.2·0.7)·2; a zero extension steps down instead.
    EXPECT_NEAR(F.apply(u, SignalExtension::kHoldLast).samples()(99, 0), 0.4 * 0.5 / (0.2 * 0.7) * 2.0, 1e-5);
    EXPECT_EQ(F.apply(u).samples()(99, 0), 0.0);
  }
}

TEST(PreviewFilter, FromAStateSpaceShowsItsFactoredFormForDisplay) {
  const PreviewFilter F = filter_of(true), G = filter_of(false);
  EXPECT_TRUE(F.is_stable());
  EXPECT_LT(F.factored_form_error(), 1e-12);
  EXPECT_EQ(G.factored_form_error(), 0.0);
  EXPECT_TRUE(testing::same_roots(F.causal().zeros(), G.causal().zeros(), 1e-12));
  EXPECT_TRUE(testing::same_roots(F.causal().poles(), G.causal().poles(), 1e-12));
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(20, 1.0, 490.0);
  EXPECT_LT((F.frequency_response(f) - G.frequency_response(f)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(testing::throws_invalid([] { PreviewFilter(StateSpace::gain(Eigen::MatrixXd::Ones(2, 1), TimeBase::discrete(kT)), 0); },
                                      "causal", "SISO"));
  EXPECT_TRUE(testing::throws_invalid([] { PreviewFilter(StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(kT)), -1); },
                                      "preview_steps"));
}

}  // namespace
}  // namespace fftune
