#include "core/ilc/noilc.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "tests/core/plant_family/plant_family.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

double relative_difference(const Signal& a, const Signal& b) {
  return (a.samples() - b.samples()).cwiseAbs().maxCoeff() / b.samples().cwiseAbs().maxCoeff();
}

TEST(Noilc, RiccatiSolutionEqualsTheLiftedOracleSiso) {
  // The process sensitivity S G of the dai-double-mass loop (relative degree 1), N = 400.
  const AxisModel axis = dai_double_mass();
  const StateSpace SG = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const Signal u(100.0 * seeded_normal(400, 1, 1), axis.sample_time_s);
  const Signal e(1e-6 * seeded_normal(400, 1, 2), axis.sample_time_s);
  // (W_u = W_du = 0 is not compared here: SG has zeros outside the unit circle, so its lifted
  // inverse grows like 2.64^N and the oracle's normal equations are hopelessly ill-conditioned;
  // the next test checks that case against the plant itself.)
  for (const NoilcWeights& w : {NoilcWeights{1e6, 1e-9, 1e-8}, NoilcWeights{1.0, 1e-12, 0.0}, NoilcWeights{1e10, 0.0, 1e-6}}) {
    const Signal fast = noilc_update(SG, u, e, w);
    const Signal oracle = noilc_update_lifted(SG, u, e, w);
    EXPECT_LT(relative_difference(fast, oracle), 1e-9) << "we " << w.we << " wu " << w.wu << " wdu " << w.wdu;
  }
}

TEST(Noilc, RiccatiSolutionEqualsTheLiftedOracleMimoWithRelativeDegreeTwo) {
  const TimeBase tb = TimeBase::discrete(1e-3);
  Eigen::VectorXcd p1(2), p2(3);
  p1 << 0.5, 0.7;
  p2 << 0.4, std::complex<double>(0.6, 0.3), std::complex<double>(0.6, -0.3);
  const StateSpace diag = append({to_state_space(Zpk(Eigen::VectorXcd(0), p1, 1.0, tb)),
                                  to_state_space(Zpk(Eigen::VectorXcd::Constant(1, 0.2), p2, 0.5, tb))});
  const StateSpace G = series(StateSpace::gain((Eigen::Matrix2d() << 1.0, 0.3, -0.4, 0.9).finished(), tb), diag);
  const Signal u(seeded_normal(250, 2, 3), 1e-3), e(seeded_normal(250, 2, 4), 1e-3);
  const NoilcWeights w{2.0, 0.01, 0.05};
  EXPECT_LT(relative_difference(noilc_update(G, u, e, w), noilc_update_lifted(G, u, e, w)), 1e-9);
}

TEST(Noilc, WithOnlyAnErrorWeightItInvertsThePlantOnARepeatedTask) {
  // W_u = W_du = 0: u* = u_i + G̃⁻¹ ẽ — the next error is zero except for the last r samples.
  const AxisModel axis = dai_double_mass();
  const StateSpace SG = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const Signal u = Signal::zeros(300, 1, axis.sample_time_s);
  Eigen::MatrixXd ev = Eigen::MatrixXd::Zero(300, 1);
  for (int k = 20; k < 250; ++k) ev(k, 0) = 1e-6 * std::sin(0.05 * k) * std::sin(0.05 * k);
  const Signal e(ev, axis.sample_time_s);
  const Signal next = noilc_update(SG, u, e, {1.0, 0.0, 0.0});
  // e_{i+1} = e_i − S G (u_{i+1} − u_i)
  VirtualStageConfig cfg{SG, StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), SG.time_base()), FeedforwardStructure::kParallel,
                         Eigen::VectorXd::Zero(1), 1, std::nullopt};
  const Eigen::MatrixXd response = VirtualStage(cfg).run({Signal::zeros(300, 1, axis.sample_time_s), next, 0}).y.samples();
  EXPECT_LT((ev - response).topRows(299).cwiseAbs().maxCoeff(), 1e-12);
}

// The generated loop of tests/core/plant_family seed 277: a 1.71 kg rigid mass behind a delay of
// 1.03 T by 3rd-order Padé, which ZOH turns into a zero at z ≈ 100, under PI + double lead at
// 1.46 ms. Its S G starts with a Markov parameter of −6.2e-9 against 6e-7 for the next: with
// w_u = 0 the optimum is the lifted inverse, which grows as 100^N, and the first update reached
// 6.6 m (the error was 28 µm). With the input-weight floor the next error — the loop itself run
// with the update, an independent simulation — is 10⁶ below this one.
TEST(Noilc, TheInputWeightFloorKeepsANonMinimumPhaseProcessBounded) {
  const testing::GeneratedLoop loop = testing::build_loop(testing::draw_loop(277));
  ASSERT_TRUE(loop.kept);
  const StateSpace SG = loop_systems(loop.plant, loop.feedback).process_sensitivity;
  ASSERT_LT(std::abs(SG.markov_parameter(1)(0, 0)), 0.02 * std::abs(SG.markov_parameter(2)(0, 0)));  // the premise
  VirtualStage stage(VirtualStageConfig{loop.plant, loop.feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt});
  const TrialSignals first = stage.run({loop.reference.position, Signal::zeros(0, 1, loop.spec.sample_time_s), 0});
  const Signal u = noilc_update(SG, Signal::zeros(first.e.length(), 1, first.e.sample_time_s()), first.e, {1.0, 0.0, 0.0});
  ASSERT_TRUE(u.samples().allFinite());
  const TrialSignals second = stage.run({loop.reference.position, u, 0});
  EXPECT_LT(second.e.samples().norm(), 1e-6 * first.e.samples().norm());
}

TEST(Noilc, RejectsBadWeightsAndShapes) {
  const AxisModel axis = dai_double_mass();
  const StateSpace SG = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const Signal u = Signal::zeros(10, 1, axis.sample_time_s);
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, u, {0.0, 0.0, 0.0}); }, "we"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, u, {1.0, -1.0, 0.0}); }, "wu"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, Signal::zeros(11, 1, axis.sample_time_s), {}); }, "e"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update_lifted(SG, Signal::zeros(30000, 1, 2e-4), Signal::zeros(30000, 1, 2e-4), {}); },
                                      "signal", "20000"));
}

}  // namespace
}  // namespace fftune
