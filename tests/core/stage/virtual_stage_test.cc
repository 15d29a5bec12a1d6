#include "core/stage/virtual_stage.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>

#include "core/presets/presets.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/star.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

/// Lifted (block lower-triangular Toeplitz) matrix of a system's impulse response over N
/// samples: y = M u with u, y stacked sample by sample (seed 003 eq. 1).
Eigen::MatrixXd lifted(const StateSpace& sys, Eigen::Index N) {
  const int p = sys.outputs(), m = sys.inputs();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N * p, N * m);
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::MatrixXd h = sys.markov_parameter(static_cast<int>(i));
    for (Eigen::Index j = 0; j + i < N; ++j) M.block((j + i) * p, j * m, p, m) = h;
  }
  return M;
}

Eigen::VectorXd stack(const Eigen::MatrixXd& x) {  // N × c → sample-major vector
  Eigen::MatrixXd t = x.transpose();
  return Eigen::Map<Eigen::VectorXd>(t.data(), t.size());
}

/// e for the parallel structure from the lifted closed loop: (I + P K) e = r − P u_ff.
Eigen::VectorXd lifted_error_parallel(const StateSpace& P, const StateSpace& K, const Eigen::VectorXd& r,
                                      const Eigen::VectorXd& uff, Eigen::Index N) {
  const Eigen::MatrixXd LP = lifted(P, N), LK = lifted(K, N);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(LP.rows(), LP.rows());
  return (I + LP * LK).partialPivLu().solve(r - LP * uff);
}

TEST(VirtualStage, ParallelLoopEqualsLiftedClosedLoopSiso) {
  const AxisModel axis = dai_double_mass();
  const Eigen::Index N = 300;
  const Reference ref = plan_fourth_order({0.002, 0.1, 10.0, 2000.0, 6e6, 0.0, 0.05}, axis.sample_time_s).reference;
  ASSERT_GE(ref.length(), N);
  Eigen::MatrixXd r = ref.position.samples().topRows(N);
  Eigen::MatrixXd uff = 25.0 * ref.acceleration.samples().topRows(N);
  VirtualStage stage(axis.simulator);
  const TrialSignals t = stage.run({Signal(r, axis.sample_time_s), Signal(uff, axis.sample_time_s), std::nullopt});
  const Eigen::VectorXd expected = lifted_error_parallel(axis.plant, axis.feedback, stack(r), stack(uff), N);
  EXPECT_LT((stack(t.e.samples()) - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  // Bookkeeping: e = r − y and u_ff as applied.
  EXPECT_LT((t.e.samples() - (t.r.samples() - t.y.samples())).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_EQ(t.u_ff.samples(), uff);
}

TEST(VirtualStage, ParallelLoopEqualsLiftedClosedLoopMimo) {
  AxisModel axis = bristow_pkm();
  const Eigen::Index N = 120;
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(N, 3);
  r.leftCols(2) = star.position.samples().middleRows(150, N);
  Eigen::MatrixXd uff = 0.01 * Eigen::MatrixXd::Random(N, 3);
  axis.simulator.noise_std.setZero();
  VirtualStage stage(axis.simulator);
  const TrialSignals t = stage.run({Signal(r.leftCols(2), axis.sample_time_s), Signal(uff, axis.sample_time_s), std::nullopt});
  const Eigen::VectorXd expected = lifted_error_parallel(axis.simulator.plant, axis.feedback, stack(r), stack(uff), N);
  EXPECT_LT((stack(t.e.samples()) - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  EXPECT_EQ(t.r.channels(), 3);  // the missing Z channel of the reference is held at zero
}

TEST(VirtualStage, SerialLoopEqualsLiftedClosedLoop) {
  AxisModel axis = feng_piezo();
  axis.simulator.structure = FeedforwardStructure::kSerial;
  axis.simulator.noise_std.setZero();
  const Eigen::Index N = 200;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(N, 1), w = Eigen::MatrixXd::Zero(N, 1);
  for (Eigen::Index k = 0; k < N; ++k) {
    r(k, 0) = 1e-6 * std::sin(0.05 * static_cast<double>(k));
    w(k, 0) = 0.2e-6 * std::cos(0.03 * static_cast<double>(k));
  }
  VirtualStage stage(axis.simulator);
  const TrialSignals t = stage.run({Signal(r, axis.sample_time_s), Signal(w, axis.sample_time_s), std::nullopt});
  // Serial: (I + P K) y = P K (r + w), e = r − y.
  const Eigen::MatrixXd LP = lifted(axis.simulator.plant, N), LK = lifted(axis.feedback, N);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd y = (I + LP * LK).partialPivLu().solve(LP * LK * (stack(r) + stack(w)));
  EXPECT_LT((stack(t.e.samples()) - (stack(r) - y)).cwiseAbs().maxCoeff(), 1e-9 * 1e-6);
}

TEST(VirtualStage, NoiseIsSeededAndHasTheStatedDeviation) {
  AxisModel axis = boeren_two_mass();
  const Signal r = Signal::zeros(20000, 1, axis.sample_time_s);
  VirtualStage a(axis.simulator), b(axis.simulator);
  const TrialSignals t1 = a.run({r, Signal::zeros(0, 1, axis.sample_time_s), 42});
  const TrialSignals t2 = b.run({r, Signal::zeros(0, 1, axis.sample_time_s), 42});
  const TrialSignals t3 = a.run({r, Signal::zeros(0, 1, axis.sample_time_s), 43});
  EXPECT_EQ(t1.y.samples(), t2.y.samples());
  EXPECT_NE(t1.y.samples(), t3.y.samples());
  // With r = 0 the measured y is the noise plus the loop's (small) reaction to it: the noise
  // itself is y_meas − y_true, which equals −e − (plant output); check its σ via a plant-free
  // stage whose controller is zero.
  VirtualStageConfig open = axis.simulator;
  open.controller = StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), TimeBase::discrete(axis.sample_time_s));
  VirtualStage c(open);
  const TrialSignals t4 = c.run({r, Signal::zeros(0, 1, axis.sample_time_s), 7});
  const double sigma = std::sqrt(t4.y.samples().squaredNorm() / 20000.0);
  EXPECT_NEAR(sigma, 0.002, 0.002 * 0.03);  // 3 % at 20 000 samples (σ̂ std ≈ 0.5 %)
}

TEST(VirtualStage, InputDisturbanceActsLikeParallelFeedforward) {
  AxisModel axis = dai_double_mass();
  const Reference ref = plan_fourth_order({0.002, 0.1, 10.0, 2000.0, 6e6}, axis.sample_time_s).reference;
  const Signal profile(5.0 * ref.acceleration.samples(), axis.sample_time_s);
  VirtualStage plain(axis.simulator);
  const TrialSignals with_ff = plain.run({ref.position, profile, std::nullopt});
  VirtualStageConfig disturbed = axis.simulator;
  disturbed.disturbance = RepeatableDisturbance{Eigen::VectorXd(0), 0.0, profile};
  VirtualStage stage(disturbed);
  const TrialSignals with_d = stage.run({ref.position, Signal::zeros(0, 1, axis.sample_time_s), std::nullopt});
  EXPECT_LT((with_d.e.samples() - with_ff.e.samples()).cwiseAbs().maxCoeff(), 1e-15);
}

// A saturating amplifier: the command u_fb + u_ff is clipped to the range, the controller is not
// told (no anti-windup). Oracle: the loop written out by hand for a first-order plant
// y[k+1] = a y[k] + b u[k] and a PI controller u_fb = k_p e + x_c, x_c[k+1] = x_c[k] + k_i e.
TEST(VirtualStage, ClipsTheCommandAsASaturatingAmplifierAndReportsIt) {
  const double T = 1e-3, a = 0.95, b = 0.05, kp = 2.0, ki = 0.2, lo = -0.5, hi = 1.0;
  const TimeBase tb = TimeBase::discrete(T);
  const StateSpace plant(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b), Eigen::MatrixXd::Identity(1, 1),
                         Eigen::MatrixXd::Zero(1, 1), tb);
  const StateSpace pi(Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Constant(1, 1, ki), Eigen::MatrixXd::Identity(1, 1),
                      Eigen::MatrixXd::Constant(1, 1, kp), tb);
  VirtualStageConfig cfg{plant, pi, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt};
  cfg.input_range = InputRange{Eigen::VectorXd::Constant(1, lo), Eigen::VectorXd::Constant(1, hi)};
  const int N = 200;
  Eigen::MatrixXd r(N, 1), w(N, 1);
  for (int k = 0; k < N; ++k) {
    r(k, 0) = k < 20 ? 0.0 : 1.0;                // a step the amplifier cannot follow at once
    w(k, 0) = k >= 100 && k < 110 ? -3.0 : 0.0;  // and a feedforward pulse beyond the lower limit
  }
  const TrialSignals t = VirtualStage(cfg).run({Signal(r, T), Signal(w, T), std::nullopt});
  double y = 0, xc = 0, peak = 0;
  int clipped = 0;
  for (int k = 0; k < N; ++k) {
    const double e = r(k, 0) - y, command = kp * e + xc + w(k, 0);
    const double u = std::clamp(command, lo, hi);
    clipped += u != command;
    peak = std::max(peak, std::abs(command));
    ASSERT_NEAR(t.y.samples()(k, 0), y, 1e-12) << k;
    ASSERT_NEAR(t.u_fb.samples()(k, 0), kp * e + xc, 1e-12) << k;
    y = a * y + b * u;
    xc += ki * e;
  }
  ASSERT_EQ(t.saturated_samples.size(), 1);
  EXPECT_EQ(t.saturated_samples(0), clipped);
  EXPECT_GT(clipped, 10);
  EXPECT_NEAR(t.command_peak(0), peak, 1e-12);
  // Without a range nothing is reported.
  cfg.input_range.reset();
  EXPECT_EQ(VirtualStage(cfg).run({Signal(r, T), Signal(w, T), std::nullopt}).saturated_samples.size(), 0);
  cfg.input_range = InputRange{Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0)};
  EXPECT_TRUE(testing::throws_invalid([&] { VirtualStage{cfg}; }, "input_range", "min < 0 < max"));
}

// Each preset's physical input range (docs/presets.md).
TEST(VirtualStage, PresetsCarryTheirActuatorRange) {
  const std::vector<std::pair<std::string, double>> ranges{
      {"dai-double-mass", 2000.0}, {"feng-piezo", 5.0}, {"boeren-two-mass", 10.0}, {"bristow-pkm", 5.0}};
  for (const auto& [name, half] : ranges) {
    const AxisModel axis = make_preset(name);
    ASSERT_TRUE(axis.simulator.input_range.has_value()) << name;
    EXPECT_EQ(axis.simulator.input_range->max, Eigen::VectorXd::Constant(axis.plant.inputs(), half)) << name;
    EXPECT_EQ(axis.simulator.input_range->min, Eigen::VectorXd::Constant(axis.plant.inputs(), -half)) << name;
  }
}

TEST(VirtualStage, RejectsMismatchedTrialInput) {
  const AxisModel axis = dai_double_mass();
  VirtualStage stage(axis.simulator);
  const double T = axis.sample_time_s;
  EXPECT_TRUE(testing::throws_invalid([&] { stage.run({Signal::zeros(10, 2, T), Signal::zeros(0, 1, T), std::nullopt}); },
                                      "reference", "channels"));
  EXPECT_TRUE(testing::throws_invalid([&] { stage.run({Signal::zeros(10, 1, T), Signal::zeros(9, 1, T), std::nullopt}); },
                                      "feedforward", "samples"));
  EXPECT_TRUE(testing::throws_invalid([&] { stage.run({Signal::zeros(10, 1, 2 * T), Signal::zeros(0, 1, T), std::nullopt}); },
                                      "reference", "sample time"));
  VirtualStageConfig bad = axis.simulator;
  bad.noise_std = Eigen::VectorXd::Constant(1, -1.0);
  EXPECT_TRUE(testing::throws_invalid([&] { VirtualStage s(bad); }, "noise_std"));
}

}  // namespace
}  // namespace fftune
