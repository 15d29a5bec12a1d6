#include "core/ilc/learner.h"

#include <gtest/gtest.h>

#include <map>
#include <numbers>

#include "core/ilc/convergence.h"
#include "core/lti/conversions.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/star.h"
#include "core/trajectory/triangle.h"
#include "core/lti/delay.h"
#include "tests/core/ff/ff_fixtures.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

Reference trajectory_one(double lead_in = 0.01) {
  return plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, lead_in, 0.05}, 2e-4).reference;
}

TEST(IlcLearner, Seed000TcInversionConvergesInAFewIterations) {
  // Seed 000 sec. III/V-A: u_{k+1} = u_k + T_c^{-1} u_fb with NMPZITC; "converges after 2 iterations".
  const AxisModel axis = dai_double_mass();
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kTcInversion;
  s.max_iterations = 5;
  IlcLearner learner(axis, trajectory_one(), s);
  VirtualStage stage(axis.simulator);
  run_ilc(learner, stage, 5);
  const auto& h = learner.history();
  ASSERT_GE(h.size(), 3u);
  EXPECT_GT(h[0].max_abs(0), 50e-6);              // ~83 µm without feedforward
  EXPECT_LT(h[2].max_abs(0), 1e-3 * h[0].max_abs(0));  // ≥ 99.9 % down after two iterations
  EXPECT_LT(h.back().max_abs(0), 1e-7);           // below 100 nm
  EXPECT_NE(learner.status(), IlcStatus::kDiverged);
}

// docs/reproductions.md's seed 000 table, both columns: with 10 ms at rest before the move the
// T_c⁻¹ u_fb ILC keeps converging (1.14 nm rms / 3.96 nm max at iteration 2, 2.7 pm max at 5);
// without it the first samples are unreachable (the NMP zeros need pre-actuation before k = 0)
// and it stalls at ≈ 3 nm rms / 27 nm max. Tolerance 10 % on the measured figures.
TEST(IlcLearner, Seed000TcInversionTableWithAndWithoutLeadIn) {
  const AxisModel axis = dai_double_mass();
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kTcInversion;
  s.max_iterations = 6;
  s.convergence_tolerance = 0.0;
  std::map<double, std::vector<IlcIteration>> runs;
  for (double lead : {0.0, 0.01}) {
    IlcLearner learner(axis, trajectory_one(lead), s);
    VirtualStage stage(axis.simulator);
    run_ilc(learner, stage, 6);
    runs[lead] = learner.history();
    ASSERT_EQ(runs[lead].size(), 6u);
  }
  const auto near = [](double got, double want) { return std::abs(got - want) <= 0.1 * want; };
  const auto& with = runs[0.01];
  const auto& without = runs[0.0];
  EXPECT_TRUE(near(with[0].rms(0), 37.8e-6)) << with[0].rms(0);
  EXPECT_TRUE(near(with[0].max_abs(0), 83.1e-6)) << with[0].max_abs(0);
  EXPECT_TRUE(near(with[1].max_abs(0), 457e-9)) << with[1].max_abs(0);
  EXPECT_TRUE(near(with[2].max_abs(0), 3.96e-9)) << with[2].max_abs(0);
  EXPECT_LT(with[5].max_abs(0), 1e-11);
  EXPECT_TRUE(near(without[0].rms(0), 38.8e-6)) << without[0].rms(0);
  EXPECT_TRUE(near(without[2].max_abs(0), 31.9e-9)) << without[2].max_abs(0);
  for (std::size_t i = 3; i < 6; ++i) {
    EXPECT_TRUE(near(without[i].rms(0), 3.1e-9)) << i << ": " << without[i].rms(0);
    EXPECT_TRUE(near(without[i].max_abs(0), 27e-9)) << i << ": " << without[i].max_abs(0);
  }
}

TEST(IlcLearner, ModelInversionWithTheTrueModelIsDeadbeat) {
  // Seed 002 eq. 8: with P̂_inv an exact inverse and Q = 1, e_1 = 0 (here up to rounding) — on an
  // ideal amplifier: the exact inverse of S G asks 3 kN at the trial's last samples (its
  // integrator, docs/reproductions.md), beyond the preset's ±2 kN motor, which clips it and
  // leaves 16 nm there.
  AxisModel axis = dai_double_mass();
  IlcSettings s;
  s.max_iterations = 2;
  IlcLearner learner(axis, trajectory_one(), s);
  VirtualStageConfig ideal = axis.simulator;
  ideal.input_range.reset();
  VirtualStage stage(ideal);
  run_ilc(learner, stage, 2);
  ASSERT_EQ(learner.history().size(), 2u);
  EXPECT_LT(learner.history()[1].max_abs(0), 1e-8 * learner.history()[0].max_abs(0));  // < 1 pm of 83 µm
  // With the motor's range the stage says it clipped.
  IlcLearner limited(axis, trajectory_one(), s);
  VirtualStage real(axis.simulator);
  const std::vector<TrialSignals> trials = run_ilc(limited, real, 2);
  ASSERT_EQ(trials.back().saturated_samples.size(), 1);
  EXPECT_GT(trials.back().saturated_samples(0), 0);
  EXPECT_GT(trials.back().command_peak(0), 2000.0);
}

TEST(IlcLearner, DivergenceStopsTheSessionBeforeARunawaySignalIsHandedOut) {
  // bristow-pkm with a 600 Hz Q is beyond Ω*: the error grows; and with a tight u_limit the
  // learner refuses the signal that would exceed it.
  const AxisModel axis = bristow_pkm();
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  IlcSettings s;
  s.q = QFilter::gaussian(600.0, 50, axis.sample_time_s);
  s.max_iterations = 20;
  IlcLearner learner(axis, star, s);
  VirtualStage stage(axis.simulator);
  run_ilc(learner, stage, 20);
  EXPECT_EQ(learner.status(), IlcStatus::kDiverged);
  EXPECT_NE(learner.status_reason().find("grew"), std::string::npos);
  EXPECT_LT(learner.iteration(), 20);

  s.q = QFilter::gaussian(150.0, 50, axis.sample_time_s);
  s.u_limit = 0.5;  // V; the converged feedforward needs about 1.4 V
  IlcLearner limited(axis, star, s);
  VirtualStage stage2(axis.simulator);
  run_ilc(limited, stage2, 5);
  EXPECT_EQ(limited.status(), IlcStatus::kDiverged);
  EXPECT_NE(limited.status_reason().find("u_limit"), std::string::npos);
  EXPECT_LE(limited.feedforward().samples().cwiseAbs().maxCoeff(), 0.5);
  for (const auto& it : limited.history()) EXPECT_LE(it.feedforward_max_abs, 0.5);
}

TEST(IlcLearner, RestoreContinuesExactlyWhereItStopped) {
  const AxisModel axis = bristow_pkm();
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  IlcSettings s;
  s.q = QFilter::gaussian(150.0, 50, axis.sample_time_s);
  s.max_iterations = 6;
  s.convergence_tolerance = 0.0;
  IlcLearner a(axis, star, s);
  VirtualStage stage(axis.simulator);
  for (int i = 0; i < 3; ++i) a.submit(stage.run({star.position, a.feedforward(), 100 + static_cast<std::uint64_t>(i)}));
  IlcLearner b(axis, star, s);
  b.restore(a.learned(), a.history(), a.status(), a.status_reason());
  const TrialSignals t = stage.run({star.position, a.feedforward(), 200});
  a.submit(t);
  b.submit(t);
  EXPECT_EQ(a.learned().samples(), b.learned().samples());
  EXPECT_EQ(b.iteration(), 4);
}

TEST(IlcLearner, RejectsTrialsThatDoNotFitAndSettingsThatCannotWork) {
  const AxisModel axis = dai_double_mass();
  const Reference ref = trajectory_one();
  IlcLearner learner(axis, ref, IlcSettings{});
  TrialSignals bad{Signal::zeros(10, 1, 2e-4), Signal::zeros(10, 1, 2e-4), Signal::zeros(10, 1, 2e-4), Signal::zeros(10, 1, 2e-4),
                   Signal::zeros(10, 1, 2e-4)};
  EXPECT_TRUE(testing::throws_invalid([&] { learner.submit(bad); }, "trial", "samples"));
  learner.stop("test");
  const Eigen::Index N = ref.length();
  TrialSignals fits{ref.position, ref.position, Signal::zeros(N, 1, 2e-4), Signal::zeros(N, 1, 2e-4), Signal::zeros(N, 1, 2e-4)};
  EXPECT_TRUE(testing::throws_invalid([&] { learner.submit(fits); }, "trial", "not waiting"));
  IlcSettings s;
  s.q = QFilter::gaussian(50.0, 600, 2e-4);
  EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(axis, ref, s); }, "q.support", "longer than the trial"));
  s = IlcSettings{};
  s.gamma = 1.5;
  EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(axis, ref, s); }, "gamma"));
  s = IlcSettings{};
  s.algorithm = IlcAlgorithm::kTcInversion;
  EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(bristow_pkm(), star_reference(StarSpec{}, 2.5e-4), s); }, "algorithm", "SISO"));
}

TEST(Convergence, Eq5AndTheTimeDomainAgreeOnBristowPkm) {
  // Frequency-domain bound (eq. 5) vs the finite-trial learning: both say 150 Hz converges and
  // 400 Hz does not; the boundary where σ̄(I − L P) reaches 1 sits near the shifted modes.
  const AxisModel axis = bristow_pkm();
  const auto at150 = analyze_model_inversion(axis, 1.0, QFilter::gaussian(150.0, 50, axis.sample_time_s));
  const auto at400 = analyze_model_inversion(axis, 1.0, QFilter::gaussian(400.0, 50, axis.sample_time_s));
  EXPECT_TRUE(at150.converges);
  EXPECT_FALSE(at400.converges);
  EXPECT_GT(at150.first_failure_hz, 350.0);
  EXPECT_LT(at150.first_failure_hz, 500.0);
  // With the true plant as the model, σ̄(I − L P) = 1 − γ everywhere.
  AxisModel exact = axis;
  exact.simulator.plant = exact.plant;
  const auto perfect = analyze_model_inversion(exact, 0.5, QFilter::none(), 200);
  EXPECT_LT((perfect.sigma.array() - 0.5).abs().maxCoeff(), 1e-9);
}

TEST(Convergence, PredictedAsymptoticErrorEqualsTheConvergedSimulation) {
  // Eq. 7 (frequency domain, A4) against 30 learning iterations in the time domain.
  AxisModel axis = bristow_pkm();
  axis.simulator.noise_std.setZero();
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  const QFilter q = QFilter::gaussian(150.0, 50, axis.sample_time_s);
  const Signal predicted = predicted_asymptotic_error(axis, 1.0, q, star.position);
  IlcSettings s;
  s.q = q;
  s.max_iterations = 40;
  s.convergence_tolerance = 0.0;
  IlcLearner learner(axis, star, s);
  VirtualStage stage(axis.simulator);
  const auto trials = run_ilc(learner, stage, 40);
  const Eigen::MatrixXd e = trials.back().e.samples();
  const Eigen::Index N = e.rows();
  // Away from the trial's ends (the finite-trial effects the A4 analysis ignores).
  EXPECT_LT((e - predicted.samples()).middleRows(100, N - 200).cwiseAbs().maxCoeff(), 1e-6 * e.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace fftune

namespace fftune {
namespace {

TEST(IlcLearner, SerialStructureLearnsThroughTheComplementarySensitivity) {
  // Seed 002 Fig. 6b: feedforward added to the reference, P = T. feng-piezo's true plant differs
  // from the model; a 150 Hz Q keeps the learning below the shifted anti-resonance.
  AxisModel axis = feng_piezo();
  axis.structure = FeedforwardStructure::kSerial;
  axis.simulator.structure = FeedforwardStructure::kSerial;
  const Reference r2 = [] {
    return reference_from_samples(triangle_reference({0.1, 2e-6, 2, 0.01, 0.02}, 1e-4).position.samples(), 1e-4);
  }();
  IlcSettings s;
  s.q = QFilter::gaussian(150.0, 100, 1e-4);
  s.max_iterations = 8;
  s.convergence_tolerance = 0.0;
  IlcLearner learner(axis, r2, s);
  EXPECT_EQ(learner.feedforward_channels(), 1);
  VirtualStage stage(axis.simulator);
  run_ilc(learner, stage, 8);
  ASSERT_NE(learner.status(), IlcStatus::kDiverged) << learner.status_reason();
  EXPECT_LT(learner.history().back().rms(0), 0.1 * learner.history().front().rms(0));
}

TEST(IlcLearner, Seed000WithZpetcInversionConvergesToo) {
  const AxisModel axis = dai_double_mass();
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kTcInversion;
  s.tc_inverse = TcInverse::kZpetc;
  s.max_iterations = 6;
  s.convergence_tolerance = 0.0;
  IlcLearner learner(axis, trajectory_one(), s);
  VirtualStage stage(axis.simulator);
  run_ilc(learner, stage, 6);
  EXPECT_LT(learner.history().back().max_abs(0), 1e-3 * learner.history().front().max_abs(0));
}

TEST(IlcLearner, ANonInvertibleModelIsRefusedNamingThePlant) {
  // A 2 × 2 plant whose outputs read one state: S G has a singular decoupling matrix.
  const double T = 1e-3;
  Eigen::Matrix2d C;
  C << 1, 0, 1, 0;
  const StateSpace plant = StateSpace::discrete(Eigen::Matrix2d::Identity() * 0.9, Eigen::Matrix2d::Identity(), C, Eigen::Matrix2d::Zero(), T);
  const StateSpace feedback = StateSpace::gain(Eigen::Matrix2d::Identity() * 0.1, TimeBase::discrete(T));
  AxisModel axis{"singular", "", T, plant, feedback, FeedforwardStructure::kParallel,
                 VirtualStageConfig{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(2), 1, std::nullopt}, "V", "m"};
  const Reference r = reference_from_samples(Eigen::MatrixXd::Zero(50, 2), T);
  EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(axis, r, IlcSettings{}); }, "plant", "singular"));
}


// Issue 18: POST /axes/{id}/ilc-sessions on this axis answered 422 "the factored (zpk) form does
// not reproduce the state-space model: relative error 1.98e-06". In state space the session
// starts, and every algorithm learns the move to the rounding floor within two iterations.
TEST(IlcLearner, EveryAlgorithmLearnsOnTheIssue18Axis) {
  const AxisModel axis = testing::issue18_axis();
  const Reference r = plan_fourth_order({0.01, 0.1, 2.0, 100.0, 1e4, 0.005, 0.05}, axis.sample_time_s).reference;
  for (const IlcAlgorithm a : {IlcAlgorithm::kTcInversion, IlcAlgorithm::kModelInversion, IlcAlgorithm::kNoilc}) {
    SCOPED_TRACE(to_string(a));
    IlcSettings s;
    s.algorithm = a;
    s.max_iterations = 3;
    s.convergence_tolerance = 0.0;
    IlcLearner learner(axis, r, s);
    VirtualStage stage(axis.simulator);
    run_ilc(learner, stage, 3);
    const auto& h = learner.history();
    ASSERT_EQ(h.size(), 3u);
    EXPECT_GT(h[0].rms(0), 1e-5);
    EXPECT_LT(h[2].rms(0), 1e-9 * h[0].rms(0));
  }
}

// The learner says how it inverted T_c. On this loop NMPZITC's learning would not converge (its
// F T_c leaves the zeros near z = −1 of the Tustin controller and of the ZOH, |1 − F T_c| = 1.23
// at 1.3 kHz), so the same update T_c⁻¹ u_fb = (S G)⁻¹ e runs through the stable inverse of S G;
// seed 000's own loop keeps NMPZITC.
TEST(IlcLearner, TcInversionSaysWhenNmpzitcWouldNotConverge) {
  const AxisModel axis = testing::issue18_axis();
  const Reference r = plan_fourth_order({0.01, 0.1, 2.0, 100.0, 1e4, 0.005, 0.05}, axis.sample_time_s).reference;
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kTcInversion;
  const IlcLearner learner(axis, r, s);
  ASSERT_EQ(learner.notes().size(), 1u);
  EXPECT_NE(learner.notes()[0].find("NMPZITC would not converge"), std::string::npos) << learner.notes()[0];
  EXPECT_EQ(learner.status_reason(), learner.notes()[0]);
  const IlcLearner dai(dai_double_mass(), trajectory_one(), s);
  EXPECT_TRUE(dai.notes().empty()) << dai.notes()[0];
}

// A 422 for what is structurally impossible, in a control engineer's words: with 4× the gain
// (GM 4.2 dB) the issue's loop is unstable, and every algorithm names the closed-loop pole.
TEST(IlcLearner, AnUnstableClosedLoopIsRefusedNamingItsPole) {
  const AxisModel axis = testing::issue18_axis(4.0);
  const Reference r = plan_fourth_order({0.01, 0.1, 2.0, 100.0, 1e4, 0.005, 0.05}, axis.sample_time_s).reference;
  for (const IlcAlgorithm a : {IlcAlgorithm::kTcInversion, IlcAlgorithm::kModelInversion, IlcAlgorithm::kNoilc}) {
    IlcSettings s;
    s.algorithm = a;
    EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(axis, r, s); }, "plant", "the closed loop has a pole at z = ")) << to_string(a);
    EXPECT_TRUE(testing::throws_invalid([&] { IlcLearner l(axis, r, s); }, "plant", "the loop is unstable"));
  }
}

// A stage with a static gain (a piezo: 1 µm/V, one mode at 150 Hz, integral control): at rest
// after the move the feedback holds u_fb = y/g ≠ 0. T_c's inverse looks r samples ahead, so the
// update is computed with u_fb held beyond the trial; with zeros there, the learned feedforward
// dropped to 0 in its last r samples and the error stayed at 1.6× its first value.
TEST(IlcLearner, TcInversionHoldsTheFeedbackBeyondTheTrialOfAStaticGainStage) {
  const double T = 5e-4, w = 2 * std::numbers::pi * 150.0, g = 1e-6;
  const StateSpace plant = series(delay_chain(2, 1, TimeBase::discrete(T)),
                                  discretize_zoh(to_state_space(TransferFunction::continuous(Eigen::VectorXd::Constant(1, g),
                                                                                             Eigen::Vector3d(1 / (w * w), 2 * 0.07 / w, 1))),
                                                 T));
  const double ki = 2 * std::numbers::pi * 15.0 / g;  // crossover ~15 Hz
  const StateSpace feedback = to_state_space(TransferFunction::discrete(Eigen::VectorXd::Constant(1, ki * T), Eigen::Vector2d(1, -1), T));
  const AxisModel axis{"piezo", "", T, plant, feedback, FeedforwardStructure::kParallel,
                       VirtualStageConfig{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt}, "V", "m"};
  const Reference r = plan_fourth_order({1e-5, 1e-3, 0.1, 20.0, 5e3, 0.01, 0.3}, T).reference;
  IlcSettings s;
  s.algorithm = IlcAlgorithm::kTcInversion;
  s.max_iterations = 3;
  s.convergence_tolerance = 0.0;
  IlcLearner learner(axis, r, s);
  VirtualStage stage(axis.simulator);
  run_ilc(learner, stage, 3);
  const auto& h = learner.history();
  ASSERT_EQ(h.size(), 3u);
  EXPECT_LT(h[2].rms(0), 1e-9 * h[0].rms(0));
  // The learned signal holds the static force at the end: u = y_end/g.
  EXPECT_NEAR(learner.learned().samples()(r.length() - 1, 0), 1e-5 / g, 1e-6 * 1e-5 / g);
}

}  // namespace
}  // namespace fftune
