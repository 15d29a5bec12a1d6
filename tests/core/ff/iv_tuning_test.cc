// Iterative feedforward tuning with instrumental variables (seed 001 Procedure 1).
#include "core/ff/iv_tuning.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/ff/basis.h"
#include "core/ff/controller.h"
#include "core/ff/procedures.h"
#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/trajectory/fourth_order.h"
#include "tests/core/ff/ff_fixtures.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::exact_basis_loop;
using testing::stage_for;
using testing::throws_invalid;

const std::vector<BasisTerm> kSeed001Terms{BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap};

Signal basis_feedforward(const Reference& r, const Eigen::VectorXd& theta) {
  return Signal(basis_regressor(r, {kSeed001Terms, BasisAlignment::kBackwardDifference}, 0) * theta, r.position.sample_time_s());
}

// Noise-free and exact in the basis: one update from θ = 0 lands on θ° = (c, m, 0, 0) and the
// next task's error vanishes (up to rounding), with either estimator.
TEST(IvTuningTest, NoiseFreeExactPlantConvergesInOneTask) {
  const auto loop = exact_basis_loop();
  VirtualStage stage = stage_for(loop, 0.0);
  for (BasisEstimator estimator : {BasisEstimator::kInstrumentalVariable, BasisEstimator::kLeastSquares}) {
    IvSettings settings;
    settings.estimator = estimator;
    const Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(4);
    const TrialSignals t0 = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta0), std::nullopt});
    const IvUpdate up = iv_update(loop.feedback, theta0, t0.r, t0.y, t0.e, settings);
    EXPECT_NEAR(up.theta_next(0), loop.damping, 1e-6 * loop.damping) << to_string(estimator);
    EXPECT_NEAR(up.theta_next(1), loop.mass, 1e-6 * loop.mass) << to_string(estimator);
    EXPECT_NEAR(up.theta_next(2), 0.0, 1e-8);
    EXPECT_NEAR(up.theta_next(3), 0.0, 1e-10);
    const TrialSignals t1 = stage.run({loop.reference.position, basis_feedforward(loop.reference, up.theta_next), std::nullopt});
    EXPECT_LT(error_metrics(t1.e).rms(0), 1e-7 * error_metrics(t0.e).rms(0));
    // From a non-zero start the bootstrap still lands on θ°.
    const Eigen::VectorXd theta2 = up.theta_next + Eigen::Vector4d(1.0, -0.5, 0.0, 0.0);
    const TrialSignals t2 = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta2), std::nullopt});
    const IvUpdate again = iv_update(loop.feedback, theta2, t2.r, t2.y, t2.e, settings);
    EXPECT_NEAR(again.theta_next(0), loop.damping, 1e-6 * loop.damping);
    EXPECT_NEAR(again.theta_next(1), loop.mass, 1e-6 * loop.mass);
  }
}

// Seed 001 sec. 3.3: with measurement noise the least-squares estimate regresses on a noisy Φ
// and is biased; the instruments, built from r only, are not. Over 30 noise seeds the IV mean
// lies within a few standard errors of θ°, the LS mean far from it (measured: IV 4.99/2.00,
// LS 4.3/1.2 for θ° = 5/2 at σ = 10 µm on a 10 mm move).
TEST(IvTuningTest, InstrumentsRemoveTheNoiseBiasOfLeastSquares) {
  const auto loop = exact_basis_loop();
  const int seeds = 30;
  Eigen::MatrixXd iv(seeds, 4), ls(seeds, 4);
  VirtualStage stage = stage_for(loop, 1e-5);
  for (int s = 0; s < seeds; ++s) {
    const Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(4);
    const TrialSignals t = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta0), 100 + s});
    IvSettings settings;
    iv.row(s) = iv_update(loop.feedback, theta0, t.r, t.y, t.e, settings).theta_next.transpose();
    settings.estimator = BasisEstimator::kLeastSquares;
    ls.row(s) = iv_update(loop.feedback, theta0, t.r, t.y, t.e, settings).theta_next.transpose();
  }
  const Eigen::RowVectorXd iv_mean = iv.colwise().mean(), ls_mean = ls.colwise().mean();
  const Eigen::RowVectorXd iv_sem =
      ((iv.rowwise() - iv_mean).array().square().colwise().sum() / (seeds - 1)).sqrt() / std::sqrt(double(seeds));
  for (int k = 0; k < 2; ++k) {
    const double truth = k == 0 ? loop.damping : loop.mass;
    EXPECT_LT(std::abs(iv_mean(k) - truth), 4 * iv_sem(k) + 0.01 * truth) << "IV parameter " << k;
    EXPECT_GT(std::abs(ls_mean(k) - truth), 0.1 * truth) << "LS parameter " << k << " should be biased";
  }
}

// The update predicts the next task's error exactly on an LTI loop without noise even when the
// plant is not in the basis: e_{j+1} = e_j − Φ θ^Δ (seed 001 eq. 14), also on the first task,
// where C_fb alone is strictly proper (the loop inverse's last samples are not used).
TEST(IvTuningTest, PredictedErrorMatchesTheNextTaskOutsideTheBasis) {
  auto loop = exact_basis_loop();
  // A plant with an extra pole: its inverse is not in span Ψ.
  Eigen::VectorXd num(1), den(2);
  num << 0.3;
  den << 1, -0.7;
  loop.plant = series(to_state_space(TransferFunction::discrete(num, den, loop.T)), loop.plant);
  // A strictly proper feedback: the lead followed by a one-sample computation delay.
  Eigen::VectorXd dn(1), dd(2);
  dn << 1;
  dd << 1, 0;
  loop.feedback = series(to_state_space(TransferFunction::discrete(dn, dd, loop.T)), loop.feedback);
  VirtualStage stage = stage_for(loop, 0.0);
  const Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(4);
  IvSettings settings;
  settings.estimator = BasisEstimator::kLeastSquares;
  const TrialSignals t0 = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta0), std::nullopt});
  const IvUpdate up = iv_update(loop.feedback, theta0, t0.r, t0.y, t0.e, settings);
  const TrialSignals t1 = stage.run({loop.reference.position, basis_feedforward(loop.reference, up.theta_next), std::nullopt});
  const Eigen::Index V = t1.e.length() - 1;  // the relative degree of C_fb is 1
  // LeastSquaresFit::residual is the predicted e_{j+1} on the rows used.
  ASSERT_EQ(up.fit.residual.size(), V);
  EXPECT_LT((up.fit.residual - t1.e.channel(0).head(V)).norm(), 1e-6 * t1.e.channel(0).norm());
  EXPECT_LT(error_metrics(t1.e).rms(0), 0.2 * error_metrics(t0.e).rms(0));
}

// The standard errors are right under IV: over 300 noise seeds (σ = 10 µm, the exact-basis loop,
// one update from θ = 0) the intervals θ̂ ± 1.96 SE and θ̂ ± SE cover the true θ° = (c, m, 0, 0)
// at their nominal 95 % and 68.3 %, within 3 binomial standard deviations (1.26 and 2.7 points
// for n = 300); the implied σ̂ is the stage's σ within 3 %. Measured: 97.0/93.7/95.0/94.3 % and
// 71.3/69.7/68.7/69.7 %. The white-residual formula gave SE(m) = 2.33 against a spread of
// 0.0039 — 100 % coverage.
TEST(IvTuningTest, IntervalsCoverTheTrueThetaAtTheirNominalRate) {
  const auto loop = exact_basis_loop();
  const double sigma = 1e-5;
  const int seeds = 300;
  VirtualStage stage = stage_for(loop, sigma);
  const Eigen::Vector4d truth(loop.damping, loop.mass, 0.0, 0.0);
  Eigen::Vector4i inside95 = Eigen::Vector4i::Zero(), inside68 = Eigen::Vector4i::Zero();
  double noise_std = 0.0;
  for (int s = 0; s < seeds; ++s) {
    const Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(4);
    const TrialSignals t = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta0), 100 + s});
    const IvUpdate up = iv_update(loop.feedback, theta0, t.r, t.y, t.e, IvSettings{});
    ASSERT_EQ(up.covariance.rows(), 4);
    for (int k = 0; k < 4; ++k) {
      const double miss = std::abs(up.theta_next(k) - truth(k)), se = up.fit.standard_errors(k);
      ASSERT_NEAR(se * se, up.covariance(k, k), 1e-12 * se * se);
      inside95(k) += miss <= 1.96 * se;
      inside68(k) += miss <= se;
    }
    noise_std += up.noise_std / seeds;
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(inside95(k) / double(seeds), 0.95, 3 * std::sqrt(0.95 * 0.05 / seeds)) << "parameter " << k;
    EXPECT_NEAR(inside68(k) / double(seeds), 0.6827, 3 * std::sqrt(0.6827 * 0.3173 / seeds)) << "parameter " << k;
  }
  EXPECT_NEAR(noise_std, sigma, 0.03 * sigma);
}

// Procedure 1's bootstrap is monitored: converged ⇔ the last solve changed θ^Δ by at most the
// tolerance (recomputed here from the history), a warning names M when it stopped there, and
// M = 1 (no bootstrap) warns of nothing. At σ = 10 µm some seeds do not settle within M = 10
// (measured: 44 of 300).
TEST(IvTuningTest, BootstrapConvergenceIsReportedWithAWarningWhenItStopsAtM) {
  const auto loop = exact_basis_loop();
  VirtualStage stage = stage_for(loop, 1e-5);
  int stopped = 0;
  for (int s = 0; s < 60; ++s) {
    const Eigen::VectorXd theta0 = Eigen::VectorXd::Zero(4);
    const TrialSignals t = stage.run({loop.reference.position, basis_feedforward(loop.reference, theta0), 100 + s});
    IvSettings settings;
    const IvUpdate up = iv_update(loop.feedback, theta0, t.r, t.y, t.e, settings);
    const auto& h = up.bootstrap_history;
    ASSERT_EQ(static_cast<int>(h.size()), up.bootstrap_iterations);
    ASSERT_GE(h.size(), 2u);
    const double change = (h.back() - h[h.size() - 2]).norm() / h.back().norm();
    EXPECT_NEAR(up.bootstrap_change, change, 1e-12 * change + 1e-300);
    EXPECT_EQ(up.bootstrap_converged, change <= settings.bootstrap_tolerance) << s;
    if (up.bootstrap_converged) {
      EXPECT_TRUE(up.warning.empty()) << up.warning;
      EXPECT_LT(up.bootstrap_iterations, settings.bootstrap_iterations + 1);
    } else {
      ++stopped;
      EXPECT_EQ(up.bootstrap_iterations, settings.bootstrap_iterations);
      EXPECT_NE(up.warning.find("stopped at M = 10"), std::string::npos) << up.warning;
      EXPECT_GT(up.bootstrap_change_se, 0.0);
    }
    settings.bootstrap_iterations = 1;
    const IvUpdate plain = iv_update(loop.feedback, theta0, t.r, t.y, t.e, settings);
    EXPECT_EQ(plain.bootstrap_iterations, 1);
    EXPECT_TRUE(plain.warning.empty());
  }
  EXPECT_GT(stopped, 0);
  EXPECT_LT(stopped, 30);
}

// The bootstrap helps on boeren-two-mass (σ = 0.002 rad; a 2 rad fourth-order move, 3 rad/s,
// 30 rad/s²): over 20 noise seeds, one update from θ = 0 with M = 1 (the instruments of θ = 0,
// i.e. of C_fb alone) leaves task 1 at a median 0.64 of task 0's RMS error (worse than task 0 in
// a quarter of the seeds), with M = 10 at 0.039 (all seeds below 0.06): measured over 40 seeds.
TEST(IvTuningTest, BootstrapHelpsOnTheTwoMass) {
  const AxisModel axis = boeren_two_mass();
  const Reference ref = plan_fourth_order({2.0, 3.0, 30.0, 600.0, 3e4, 0.05, 1.0}, axis.sample_time_s).reference;
  VirtualStage stage(axis.simulator);
  const auto rms = [](const Signal& e) { return error_metrics(e).rms(0); };
  std::map<int, std::vector<double>> ratio;
  for (int s = 0; s < 20; ++s) {
    const TrialSignals t0 = stage.run({ref.position, Signal::zeros(ref.length(), 1, axis.sample_time_s), 1000 + s});
    for (int M : {1, 10}) {
      IvSettings settings;
      settings.bootstrap_iterations = M;
      const IvUpdate up = iv_update(axis.feedback, Eigen::VectorXd::Zero(4), t0.r, t0.y, t0.e, settings);
      const FeedforwardController c = FeedforwardController::iv_basis(settings.terms, up.theta_next, axis.sample_time_s);
      const TrialSignals t1 = stage.run({ref.position, c.feedforward(ref), 5000 + s});
      ratio[M].push_back(rms(t1.e) / rms(t0.e));
      EXPECT_NEAR(up.noise_std, 0.002, 0.0002) << "M " << M << ", seed " << s;  // the preset's σ
    }
  }
  for (auto& [M, r] : ratio) std::sort(r.begin(), r.end());
  EXPECT_GT(ratio[1][10], 0.3);
  EXPECT_LT(ratio[10][10], 0.06);
  EXPECT_LT(ratio[10].back(), 0.1);
}

// Seed 001 sec. 4: Procedure 1 from θ⁰ = 0 on the preset closest to its stage (a rigid-body
// stage sampled at 200 µs: dai-double-mass, 25 kg, trajectory one of seed 000 Table II), the
// paper's ≈ 97 % reduction of the peak and of the two-norm of the error within 2–3 tasks.
// Measured: task 2 (after one update) −99.3 % peak, −99.7 % two-norm, and θ_a = 24.99 kg
// (m1 + m2 = 25 kg, seed 000 Table I). One update suffices here — the paper: "only a single task
// is sufficient" when the loop is LTI and noise-free, as this one is.
TEST(IvTuningTest, Seed001ExperimentOnTheDoubleMass) {
  const AxisModel axis = dai_double_mass();
  const Reference r = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, axis.sample_time_s).reference;
  VirtualStage stage(axis.simulator);
  TuningSpec spec;
  IterativeTuner tuner(axis, spec);
  std::vector<ErrorMetrics> m;
  for (int task = 0; task < 3; ++task) {
    const TrialSignals t = stage.run({r.position, tuner.controller().feedforward(r), std::nullopt});
    m.push_back(error_metrics(t.e));
    tuner.submit(t, 0);
  }
  for (int task : {1, 2}) {
    EXPECT_LT(m[task].max_abs(0), 0.05 * m[0].max_abs(0)) << "task " << task + 1;
    EXPECT_LT(m[task].two_norm(0), 0.05 * m[0].two_norm(0)) << "task " << task + 1;
  }
  EXPECT_NEAR(tuner.theta()(1), 25.0, 0.025);  // θ_a: the mass (seed 001 eq. 9)
}

TEST(IvTuningTest, BadInputNamesTheField) {
  const auto loop = exact_basis_loop();
  VirtualStage stage = stage_for(loop, 0.0);
  const TrialSignals t = stage.run({loop.reference.position, Signal::zeros(loop.reference.length(), 1, loop.T), std::nullopt});
  IvSettings settings;
  const Eigen::VectorXd theta = Eigen::VectorXd::Zero(4);
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, Eigen::VectorXd::Zero(3), t.r, t.y, t.e, settings); }, "theta"));
  const Signal shorter(t.y.samples().topRows(t.y.length() - 1), loop.T);
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, theta, t.r, shorter, t.e, settings); }, "y"));
  const Signal other_rate(t.e.samples(), 2 * loop.T);
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, theta, t.r, t.y, other_rate, settings); }, "e"));
  IvSettings bad = settings;
  bad.bootstrap_iterations = 0;
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, theta, t.r, t.y, t.e, bad); }, "bootstrap_iterations"));
  bad = settings;
  bad.terms = {BasisTerm::kAcceleration, BasisTerm::kAcceleration};
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, Eigen::VectorXd::Zero(2), t.r, t.y, t.e, bad); }, "terms", "twice"));
  // A reference at rest does not excite the basis: the error names the reference.
  const Signal rest = Signal::zeros(t.r.length(), 1, loop.T);
  EXPECT_TRUE(throws_invalid([&] { iv_update(loop.feedback, theta, rest, rest, rest, settings); }, "reference"));
}

}  // namespace
}  // namespace fftune
