#include "core/ilc/noilc.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/metrics/metrics.h"
#include "core/signal/filter.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/triangle.h"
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

// With W_u = W_du = 0 the update inverts the process over the whole trial, the last samples
// included, which only the first Markov parameter reaches: on feng-piezo a 2 µm, 20 Hz triangle
// got 350 V at its end against the amplifier's ±5 V before noilc_update floored W_u. noilc_weights_within raises W_u to the
// smallest grid value (10⁻¹² w_e ‖SP‖²_∞) that keeps the predicted feedforward within 80 % of the
// range, and the real (saturating) stage then stays in range with the error of W_u = 0 (1.5 nm).
TEST(Noilc, WeightsWithinTheActuatorRangeBoundTheInputOnFengPiezo) {
  const AxisModel axis = feng_piezo();
  const LoopSystems loops = loop_systems(axis.plant, axis.feedback);
  const Reference r = triangle_reference({0.05, 2e-6, 1, 0.01, 0.03}, axis.sample_time_s);
  const Signal e0 = filter_causal(loops.sensitivity, r.position);
  const Signal zero = Signal::zeros(r.length(), 1, axis.sample_time_s);
  const double limit = axis.simulator.input_range->max(0);
  // noilc_update's own input-weight floor (10⁻¹² w_e Σ‖h_k‖², issue 18) already bounds the update
  // of W_u = 0 here: 0.54 V (measured; 350 V before the floor).
  EXPECT_LT(noilc_update(loops.process_sensitivity, zero, e0, {1.0, 0.0, 0.0}).samples().cwiseAbs().maxCoeff(), 0.2 * limit);
  const NoilcWeightChoice c = noilc_weights_within(loops.process_sensitivity, {e0}, axis.simulator.input_range->max, NoilcWeights{});
  ASSERT_TRUE(c.within);
  EXPECT_GT(c.weights.wu, 0.0);
  EXPECT_NEAR(c.relative_wu, 1e-12, 1e-24);
  EXPECT_NEAR(c.weights.wu, 1e-12 * std::pow(hinf_norm_on_grid(loops.process_sensitivity), 2), 1e-30);
  EXPECT_LE(c.predicted_peak_fraction, 0.8);
  // On the true plant, through the ±5 V amplifier, eight iterations.
  VirtualStage stage(axis.simulator);
  Signal u = zero;
  double last_rms = 0.0;
  for (int i = 0; i < 8; ++i) {
    const TrialSignals t = stage.run({r.position, u, 100 + static_cast<std::uint64_t>(i)});
    EXPECT_EQ(t.saturated_samples(0), 0) << i;
    EXPECT_LT(t.command_peak(0), 0.8 * limit) << i;
    u = noilc_update(loops.process_sensitivity, u, t.e, c.weights);
    last_rms = error_metrics(t.e).rms(0);
  }
  EXPECT_LT(last_rms, 3e-9);
}

// Riccati = lifted oracle at the weights the product uses: compare's choice within the input
// range on each SISO preset, sensor noise included (short references, the oracle is O(N³)), and
// that choice plus a W_du as a user may add. Measured agreement 1e-9 … 3e-10 relative.
TEST(Noilc, RiccatiEqualsTheLiftedOracleAtTheWeightsChosenForEachPreset) {
  struct Case {
    AxisModel axis;
    Reference reference;
  };
  const AxisModel feng = feng_piezo(), dai = dai_double_mass(), boeren = boeren_two_mass();
  const std::vector<Case> cases{
      {feng, triangle_reference({0.02, 2e-6, 1, 0.005, 0.01}, feng.sample_time_s)},
      {dai, plan_fourth_order({0.02, 0.6, 30.0, 2000.0, 6e6, 0.005, 0.02}, dai.sample_time_s).reference},
      {boeren, plan_fourth_order({0.2, 3.0, 30.0, 600.0, 3e4, 0.02, 0.1}, boeren.sample_time_s).reference}};
  for (const Case& c : cases) {
    ASSERT_LE(c.reference.length(), 700) << c.axis.name;
    const LoopSystems loops = loop_systems(c.axis.plant, c.axis.feedback);
    const Signal e0 = filter_causal(loops.sensitivity, c.reference.position);
    // As compare chooses them: the stage's sensor noise in the prediction.
    const NoilcWeightChoice choice = noilc_weights_within(loops.process_sensitivity, {e0}, c.axis.simulator.input_range->max, {}, 5, 0.8,
                                                          NoilcNoise{loops.sensitivity, c.axis.simulator.noise_std, 1});
    EXPECT_TRUE(choice.within) << c.axis.name;
    const Signal u(1e-3 * c.axis.simulator.input_range->max(0) * seeded_normal(c.reference.length(), 1, 5), c.axis.sample_time_s);
    for (NoilcWeights w : {choice.weights, NoilcWeights{choice.weights.we, choice.weights.wu, 1e3 * choice.weights.wu}}) {
      const Signal fast = noilc_update(loops.process_sensitivity, u, e0, w);
      const Signal oracle = noilc_update_lifted(loops.process_sensitivity, u, e0, w);
      EXPECT_LT(relative_difference(fast, oracle), 1e-7) << c.axis.name << ": wu " << w.wu << " wdu " << w.wdu;
    }
  }
}

TEST(Noilc, RejectsBadWeightsAndShapes) {
  const AxisModel axis = dai_double_mass();
  const StateSpace SG = loop_systems(axis.plant, axis.feedback).process_sensitivity;
  const Signal u = Signal::zeros(10, 1, axis.sample_time_s);
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, u, {0.0, 0.0, 0.0}); }, "we"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, u, {1.0, -1.0, 0.0}); }, "wu"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update(SG, u, Signal::zeros(11, 1, axis.sample_time_s), {}); }, "e"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_update_lifted(SG, Signal::zeros(5000, 1, 2e-4), Signal::zeros(5000, 1, 2e-4), {}); },
                                      "signal", "4000"));
  EXPECT_TRUE(testing::throws_invalid([&] { noilc_weights_within(SG, {u}, Eigen::VectorXd::Zero(1), {}); }, "limit"));
}

}  // namespace
}  // namespace fftune
