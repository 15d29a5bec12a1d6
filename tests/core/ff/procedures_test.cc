// Feedforward controllers as values and the tuning procedures run against a virtual stage.
#include "core/ff/procedures.h"

#include <gtest/gtest.h>

#include "core/ff/controller.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/conversions.h"
#include "core/presets/feng_parameters.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/reference.h"
#include "core/trajectory/triangle.h"
#include "tests/core/ff/ff_fixtures.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;

Reference dai_trajectory(double v, double a, double j) { return plan_fourth_order({0.06, v, a, j, 6e6, 0.01, 0.05}, 2e-4).reference; }

// Seed 000 sec. V–VII on the dai double mass, the whole procedure: the fit lands on the values of
// an independent numpy implementation (24.9997 kg, 0.009934 kg s, 2.127e-6 kg s²; the paper's
// 25 / 0.01 / 2.16e-6 differ in the small terms, its Remark 2), and acc/jerk/snap + ΔF lowers the
// error well below acc/jerk/snap alone on trajectory one AND on trajectory two, which it was not
// trained on (Fig. 9b). Measured: basis 12.1 / 11.9 nm rms, basis + ΔF 0.58 / 0.61 nm.
TEST(PipelineTest, Seed000ProcedureOnTheDoubleMass) {
  const AxisModel axis = dai_double_mass();
  VirtualStage stage(axis.simulator);
  const Reference one = dai_trajectory(0.6, 30, 2000), two = dai_trajectory(0.7, 25, 2500);
  PipelineSpec spec;
  spec.search.d_max = 10;  // the curve has flattened by d = 5; keeps the test cheap
  spec.search.m_max = 16;
  spec.search.n_max = 4;
  const PipelineResult r = run_pipeline(axis, stage, one, {two}, spec, nullptr);
  ASSERT_TRUE(r.basis);
  EXPECT_NEAR(r.basis_fit.coefficients(0), 24.9997, 1e-4 * 25);
  EXPECT_NEAR(r.basis_fit.coefficients(1), 0.009934, 2e-3 * 0.009934);
  EXPECT_NEAR(r.basis_fit.coefficients(2), 2.127e-6, 2e-3 * 2.127e-6);
  ASSERT_TRUE(r.basis_deltaf);
  EXPECT_TRUE(r.search.best_model.is_stable());
  auto stage_rms = [&](const std::string& name, int ref) {
    for (const auto& s : r.stages)
      if (s.name == name && s.reference_index == ref) return s.rms;
    ADD_FAILURE() << "no stage " << name << " on reference " << ref;
    return 0.0;
  };
  for (int ref : {0, 1}) {
    EXPECT_LT(stage_rms("basis", ref), 1e-3 * stage_rms("no_feedforward", ref));
    EXPECT_LT(stage_rms("basis+deltaf", ref), 0.1 * stage_rms("basis", ref)) << "reference " << ref;
  }
  // The residual ILC on the training reference is what the ΔF approximates.
  EXPECT_LT(stage_rms("basis+ilc", 0), stage_rms("basis+deltaf", 0));
  // Every stage row carries its error signal.
  for (const auto& s : r.stages) EXPECT_EQ(s.error.length(), s.reference_index == 0 ? one.length() : two.length());
}

// Seed 003 Table 1 on the virtual piezo (1 nm sensor noise; true plant +10 % gain, resonance and
// anti-resonance 1 % below the model): eight iterations on the fixed reference r2, all methods
// from θ = 0. NOILC ends best (paper 5.88 nm; here 1.6 nm), and MDI (both estimators) beats ZPETC,
// which cannot learn. Measured at iteration 8: ZPETC 23.9, NOILC 1.60, basis LS 24.9, MDI IV 10.2,
// MDI LS 2.81 nm rms.
TEST(CompareTest, Seed003Table1NoilcIsBestOnAFixedReference) {
  const AxisModel axis = feng_piezo();
  VirtualStage stage(axis.simulator);
  const Reference r2 = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  CompareSpec spec;
  spec.methods = {"zpetc", "noilc", "basis_ls", "mdi", "mdi_ls"};
  const CompareResult c = compare_methods(axis, stage, {{&r2, 8}}, spec, nullptr);
  ASSERT_EQ(c.iterations.size(), 8u);
  const auto& last = c.iterations.back().rms;
  for (const auto& m : {"zpetc", "basis_ls", "mdi", "mdi_ls"}) EXPECT_LT(last.at("noilc"), last.at(m)) << m;
  EXPECT_LT(last.at("noilc"), 3e-9);  // within 3× the 1 nm noise floor
  // It converged: the last iterations are no worse than the third (no drift).
  EXPECT_LT(last.at("noilc"), c.iterations[2].rms.at("noilc"));
  for (const auto& m : {"mdi", "mdi_ls"}) EXPECT_LT(last.at(m), last.at("zpetc")) << m;
}

// The robustness limit behind that choice of true plant: with the resonance and anti-resonance 2 %
// below the model (208 / 157 Hz against 212 / 160, damping 0.2 %), the phase of P/P̂ swings
// through ±180° over bands the triangle's harmonics excite, and NOILC with W_u = W_du = 0 does not
// converge — after reaching ~11 nm at iterations 2–3 it rises to ~48 nm by iteration 7 (measured).
TEST(CompareTest, NoilcDriftsWhenTheResonanceIsTwoPercentOff) {
  AxisModel axis = feng_piezo();
  axis.simulator.plant = to_state_space(feng_plant_zpk(feng::kTrueGainScale, 208.0, 157.0));
  VirtualStage stage(axis.simulator);
  const Reference r2 = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  const CompareResult c = compare_methods(axis, stage, {{&r2, 8}}, CompareSpec{{"noilc"}, {}, 4}, nullptr);
  double best = c.iterations[1].rms.at("noilc");
  for (int i = 2; i < 4; ++i) best = std::min(best, c.iterations[static_cast<std::size_t>(i)].rms.at("noilc"));
  EXPECT_GT(c.iterations.back().rms.at("noilc"), 3.0 * best);
}

// Seed 003 Table 2 on the same virtual piezo: on references r1 → r2 → r3 (5 iterations each),
// NOILC learns the reference it is on and its error jumps when the reference changes, while MDI
// carries over and beats ZPETC and the polynomial basis — with the paper's IV estimator and with
// least squares. (With the delayed-reference instruments of eq. 26 the IV estimate solves
// Zᵀe = 0, not min ‖e‖, and leaves corner errors of ~250 nm; docs/reproductions.md.)
TEST(CompareTest, Seed003OrderingsOnVaryingReferences) {
  const AxisModel axis = feng_piezo();
  VirtualStage stage(axis.simulator);
  const double T = axis.sample_time_s;
  const Reference r1 = triangle_reference({0.1, 1.5e-6, 2, 0.01, 0.03}, T);
  const Reference r2 = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, T);
  const Reference r3 = triangle_reference({0.1, 2e-6, 2, 0.02, 0.02}, T);  // r2 delayed by 0.01 s
  CompareSpec spec;
  spec.methods = {"zpetc", "noilc", "ilc", "basis_ls", "mdi", "mdi_ls"};
  const CompareResult c = compare_methods(axis, stage, {{&r1, 5}, {&r2, 5}, {&r3, 5}}, spec, nullptr);
  ASSERT_EQ(c.iterations.size(), 15u);
  auto rms = [&](int it, const std::string& m) { return c.iterations[static_cast<std::size_t>(it)].rms.at(m); };
  // NOILC: good on the reference it learned, worse right after each change.
  EXPECT_LT(rms(2, "noilc"), rms(2, "zpetc"));
  // (paper: 6.01 → 78.9 nm and 5.77 → 234 nm; measured here 2.1 → 59 and 1.6 → 161 nm)
  EXPECT_GT(rms(5, "noilc"), 10.0 * rms(4, "noilc"));
  EXPECT_GT(rms(10, "noilc"), 30.0 * rms(9, "noilc"));
  // MDI on varying references: better than ZPETC and than the polynomial basis at the end of each
  // block and right after each change.
  for (int it : {4, 5, 9, 10, 14})
    for (const char* mdi : {"mdi", "mdi_ls"}) {
      EXPECT_LT(rms(it, mdi), rms(it, "zpetc")) << mdi << " iteration " << it;
      EXPECT_LT(rms(it, mdi), rms(it, "basis_ls")) << mdi << " iteration " << it;
    }
  // Seed 000's ILC, carried across references the same way, also learns the reference it is on
  // and loses it when the reference changes.
  EXPECT_LT(rms(4, "ilc"), 0.5 * rms(0, "ilc"));
  EXPECT_GT(rms(10, "ilc"), 2.0 * rms(9, "ilc"));
  // …and than NOILC right after a change (on a fixed reference NOILC is the best, Table 1).
  for (int it : {5, 10}) EXPECT_LT(rms(it, "mdi_ls"), rms(it, "noilc")) << "iteration " << it;
  // The fixed inverse does not learn: its error depends on the reference only.
  EXPECT_NEAR(rms(6, "zpetc"), rms(8, "zpetc"), 0.02 * rms(6, "zpetc"));
  EXPECT_EQ(c.controllers.count("mdi_ls"), 1u);
  EXPECT_EQ(c.controllers.at("mdi_ls").kind(), "mdi");
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}}, CompareSpec{{"zpetc", "lqr"}, {}, 4}, nullptr); }, "methods", "lqr"));
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}}, CompareSpec{{"mdi", "mdi"}, {}, 4}, nullptr); }, "methods", "twice"));
  const Reference shorter = triangle_reference({0.1, 2e-6, 1, 0.01, 0.03}, T);
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}, {&shorter, 1}}, CompareSpec{{"noilc"}, {}, 4}, nullptr); }, "schedule"));
}

// Task by task with the exact-in-basis plant: the tuner reaches θ° after one task and stays.
TEST(IterativeTunerTest, ConvergesOnTheExactPlantAndGuardsTheStage) {
  const auto loop = testing::exact_basis_loop();
  const AxisModel axis{"exact", "", loop.T, loop.plant, loop.feedback, FeedforwardStructure::kParallel,
                       VirtualStageConfig{loop.plant, loop.feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt},
                       "N", "m"};
  VirtualStage stage(axis.simulator);
  IterativeTuner tuner(axis, TuningSpec{});
  EXPECT_TRUE(run_tuning(tuner, stage, {{&loop.reference, 3}}, nullptr).completed);
  ASSERT_EQ(tuner.history().size(), 3u);
  EXPECT_NEAR(tuner.theta()(0), loop.damping, 1e-6 * loop.damping);
  EXPECT_NEAR(tuner.theta()(1), loop.mass, 1e-6 * loop.mass);
  EXPECT_LT(tuner.history()[1].rms, 1e-7 * tuner.history()[0].rms);
  EXPECT_EQ(tuner.controller().kind(), "iv_basis");
  // A u_limit below the first non-zero feedforward stops the run before the stage gets it.
  TuningSpec guarded;
  guarded.u_limit = 1e-3;
  IterativeTuner small(axis, guarded);
  const TuningOutcome stopped = run_tuning(small, stage, {{&loop.reference, 3}}, nullptr);
  EXPECT_EQ(small.history().size(), 1u);  // the feedback-only task ran; the tuned one would exceed
  EXPECT_FALSE(stopped.completed);
  EXPECT_FALSE(stopped.diverged);
  EXPECT_NE(stopped.reason.find("u_limit"), std::string::npos);
  EXPECT_TRUE(throws_invalid([&] { small.restore(Eigen::VectorXd::Zero(2), {}); }, "theta"));
  const AxisModel mimo = bristow_pkm();
  EXPECT_TRUE(throws_invalid([&] { IterativeTuner bad(mimo, TuningSpec{}); }, "axis"));
  EXPECT_TRUE(throws_invalid([&] { run_tuning(tuner, stage, {}, nullptr); }, "schedule"));
}

// Seed 001's basis (zero static gain) on the piezo (static gain) makes the error grow: the run
// stops as diverged and the tuner goes back to the best task's θ (θ = 0, feedback only).
TEST(IterativeTunerTest, DivergenceStopsTheRunAndRestoresTheBestTheta) {
  const AxisModel axis = feng_piezo();
  VirtualStage stage(axis.simulator);
  const Reference r = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  IterativeTuner tuner(axis, TuningSpec{});
  const TuningOutcome o = run_tuning(tuner, stage, {{&r, 8}}, nullptr);
  EXPECT_TRUE(o.diverged) << o.reason;
  EXPECT_LT(tuner.history().size(), 8u);
  EXPECT_EQ(tuner.theta(), Eigen::VectorXd::Zero(4));
}

// The planned basis is the FIR Σ θ_i ((z − 1)/T)^i on the position: feedforward() equals that FIR
// applied by hand, and frequency_response() is its transform.
TEST(FeedforwardControllerTest, BasisIsTheForwardDifferenceFir) {
  const double T = 2e-4;
  const Reference r = dai_trajectory(0.6, 30, 2000);
  Eigen::Vector3d theta(25.0, 0.01, 2e-6);
  const FeedforwardController c = FeedforwardController::basis(BasisSpec{}, theta, T);
  const Eigen::VectorXd p = r.position.channel(0);
  const Eigen::Index N = p.size();
  // Forward differences with the position held after the end (the reference convention).
  auto diff = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(N);
    for (Eigen::Index k = 0; k + 1 < N; ++k) d(k) = (x(k + 1) - x(k)) / T;
    return d;
  };
  const Eigen::VectorXd v = diff(p), a = diff(v), j = diff(a), s = diff(j);
  const Eigen::VectorXd expected = theta(0) * a + theta(1) * j + theta(2) * s;
  const Eigen::VectorXd got = c.feedforward(r).channel(0);
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  Eigen::VectorXd f(3);
  f << 1.0, 100.0, 1000.0;
  const Eigen::VectorXcd h = c.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> q = (std::polar(1.0, 2 * std::numbers::pi * f(i) * T) - 1.0) / T;
    const std::complex<double> want = theta(0) * q * q + theta(1) * q * q * q + theta(2) * q * q * q * q;
    EXPECT_LT(std::abs(h(i) - want), 1e-12 * std::abs(want));
  }
  // Another sample time is refused, naming both.
  const Reference other = plan_fourth_order({0.06, 0.6, 30, 2000, 6e6, 0.01, 0.05}, 1e-4).reference;
  EXPECT_TRUE(throws_invalid([&] { c.feedforward(other); }, "reference", "0.0001"));
  // An ILC signal only fits its own reference.
  const FeedforwardController ilc = FeedforwardController::ilc_signal(Signal::zeros(N - 1, 1, T));
  EXPECT_TRUE(throws_invalid([&] { ilc.feedforward(r); }, "reference", "learned on"));
  EXPECT_FALSE(ilc.has_frequency_response());
  // An unstable ΔF is refused.
  DeltaFModel unstable;
  unstable.b = Eigen::VectorXd::Ones(1);
  unstable.a = Eigen::Vector2d(1.0, -1.2);
  unstable.sample_time_s = T;
  EXPECT_TRUE(throws_invalid([&] { FeedforwardController::basis_deltaf(BasisSpec{}, theta, unstable); }, "deltaf"));
  EXPECT_TRUE(throws_invalid([&] { FeedforwardController::basis(BasisSpec{}, Eigen::Vector2d(1, 2), T); }, "coefficients"));
}

TEST(FeedforwardControllerTest, ModelInverseAndMdiApplyTheirFilters) {
  const AxisModel axis = feng_piezo();
  const Reference r = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  const PreviewFilter f = zpetc(siso_zpk(axis.plant));
  const FeedforwardController z = FeedforwardController::model_inverse("zpetc", f);
  // z^p G on the reference with its last sample held: over the last p samples G runs on the held
  // position (PreviewFilter::apply's forward shift alone would put zeros there).
  const Eigen::Index N = r.length(), p = f.preview_steps();
  ASSERT_GT(p, 0);
  Eigen::VectorXd held(N + p);
  held.head(N) = r.position.channel(0);
  held.tail(p).setConstant(r.position.channel(0)(N - 1));
  const Eigen::VectorXd expected = f.apply(Signal(held, axis.sample_time_s)).channel(0).head(N);
  EXPECT_LT((z.feedforward(r).channel(0) - expected).norm(), 1e-12 * expected.norm());
  EXPECT_TRUE(throws_invalid([&] { FeedforwardController::model_inverse("lqg", f); }, "kind"));
  MdiController m{mdi_model_part(axis.plant), Eigen::Vector4d(1e6, 2e6, -1e6, 0.5e6)};
  const FeedforwardController c = FeedforwardController::mdi(m);
  EXPECT_LT((c.feedforward(r).samples() - m.feedforward(r.position).samples()).norm(), 1e-12 * m.feedforward(r.position).samples().norm());
}

}  // namespace
}  // namespace fftune
