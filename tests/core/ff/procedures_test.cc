// Feedforward controllers as values and the tuning procedures run against a virtual stage.
#include "core/ff/procedures.h"

#include <gtest/gtest.h>

#include <random>

#include "core/ff/controller.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/conversions.h"
#include "core/lti/polynomial.h"
#include "core/presets/feng_parameters.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/reference.h"
#include "core/trajectory/triangle.h"
#include "tests/core/ff/ff_fixtures.h"
#include "tests/core/plant_family/plant_family.h"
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
  PipelineSpec spec;  // not const: rerun below with seed 000's rule for d
  spec.search.d_max = 10;  // the curve has flattened by d = 5; keeps the test cheap
  spec.search.m_max = 16;
  spec.search.n_max = 4;
  spec.search.pole_margin = 0.0;  // the paper's search: any stable ΔF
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
  EXPECT_TRUE(r.deltaf_decision.accepted) << r.deltaf_decision.reason;
  EXPECT_EQ(r.recommended, "basis+deltaf");
  // Fig. 9b e2: the ILC signal learned on trajectory one, applied on trajectory two, is worse than
  // the basis alone (measured 14.2 nm rms / 51.4 nm max against 11.9 / 41.6).
  auto stage_max = [&](const std::string& name, int ref) {
    for (const auto& s : r.stages)
      if (s.name == name && s.reference_index == ref) return s.max_abs;
    ADD_FAILURE() << "no stage " << name << " on reference " << ref;
    return 0.0;
  };
  EXPECT_GT(stage_rms("basis+training_ilc", 1), 1.1 * stage_rms("basis", 1));
  EXPECT_NEAR(stage_rms("basis+training_ilc", 1), 14.2e-9, 1.4e-9);
  EXPECT_NEAR(stage_max("basis+training_ilc", 1), 51.4e-9, 5.1e-9);
  // Fig. 9a e3: ΔF without its forward shift (d = 0) is no better than the basis alone (12.8 nm
  // against 12.1 on trajectory one), twenty times worse than with it: non-causality is the point.
  ASSERT_TRUE(r.best_d0.has_value());
  for (int ref : {0, 1}) {
    EXPECT_GT(stage_rms("basis+deltaf_d0", ref), 0.9 * stage_rms("basis", ref)) << ref;
    EXPECT_GT(stage_rms("basis+deltaf_d0", ref), 10.0 * stage_rms("basis+deltaf", ref)) << ref;
  }
  // Seed 000's rule for d: the first d on the floor of the best-per-d curve (d = 5, 0.00449 N),
  // beside the global minimum (d = 7, 0.00431 N).
  ASSERT_TRUE(r.first_flat.has_value());
  EXPECT_EQ(r.first_flat->d, 5);
  EXPECT_NEAR(r.first_flat->output_error_rms, 0.00449, 0.0002);
  EXPECT_EQ(r.search.best.d, 7);
  EXPECT_NEAR(r.search.best.output_error_rms, 0.00431, 0.0002);
  ASSERT_TRUE(r.selected.has_value());
  EXPECT_EQ(r.selected->d, 7);  // the default selection: the minimum
  // Every stage row carries its error signal.
  for (const auto& s : r.stages) EXPECT_EQ(s.error.length(), s.reference_index == 0 ? one.length() : two.length());
  // With seed 000's rule selected the controller uses d = 5: 0.53 / 0.57 nm rms (measured) — better
  // tracking than the minimum's 0.58 / 0.61 nm, though its fit error is 4 % higher.
  spec.deltaf_selection = DeltaFSelection::kFirstFlat;
  VirtualStage again(axis.simulator);
  const PipelineResult flat = run_pipeline(axis, again, one, {two}, spec, nullptr);
  ASSERT_TRUE(flat.selected.has_value());
  EXPECT_EQ(flat.selected->d, 5);
  for (const auto& s : flat.stages)
    if (s.name == "basis+deltaf") {
      EXPECT_LT(s.rms, stage_rms("basis+deltaf", s.reference_index)) << s.reference_index;
    }
}

// The reproducible instance of issue 18 (tests/core/ff/ff_fixtures.h issue18_axis) on a move
// with no rest after it (dwell 0, the API's default): the loop is still settling when the trial
// ends, and the ILC signal the pipeline learns by stable inversion ends in a Nyquist-rate
// oscillation growing as (−1.46)^k over its last ~30 samples to 4.5e4 N (measured through the
// daemon) — the plant's zero at z = −1.46, from ZOH of the Padé delay, annihilates it, so the
// error never shows it; the inverse's gain near Nyquist amplifies the settling at the end. The
// basis fitted to that signal explains nothing of it and is 8× worse than no feedforward: the
// pipeline recommends no controller and says why, rather than the basis. That is the pipeline
// run on the reference as given (pad_references = false); by default it adds the rest the loop
// needs after the move (pipeline_padding) and the basis is then 1e5× better than no feedforward.
TEST(PipelineTest, ABasisWorseThanNoFeedforwardIsNotRecommended) {
  const AxisModel axis = testing::issue18_axis();
  const Reference r = plan_fourth_order({0.01, 0.1, 2.0, 100.0, 1e4}, axis.sample_time_s).reference;
  PipelineSpec spec;
  spec.search.d_max = 4;
  spec.search.m_max = 4;
  spec.search.n_max = 2;
  {
    VirtualStage stage(axis.simulator);
    const PipelineResult padded = run_pipeline(axis, stage, r, {}, spec, nullptr);
    EXPECT_GT(padded.padding.dwell, 0);
    double none = 0, basis = 0;
    for (const auto& s : padded.stages) {
      if (s.name == "no_feedforward") none = s.rms;
      if (s.name == "basis") basis = s.rms;
    }
    EXPECT_LT(basis, 1e-4 * none);
    EXPECT_NE(padded.recommended, "none");
  }
  spec.pad_references = false;
  VirtualStage stage(axis.simulator);
  const PipelineResult p = run_pipeline(axis, stage, r, {}, spec, nullptr);
  double none = 0, basis = 0;
  for (const auto& s : p.stages) {
    if (s.name == "no_feedforward") none = s.rms;
    if (s.name == "basis") basis = s.rms;
  }
  ASSERT_GT(basis, none) << "the premise";
  EXPECT_EQ(p.recommended, "none");
  EXPECT_NE(p.recommendation_reason.find("not better than no feedforward on the training reference"), std::string::npos) << p.recommendation_reason;
  // The premise's cause: the learned signal's peak sits in its last 30 samples.
  const Eigen::VectorXd u = p.ilc_signal.channel(0);
  EXPECT_GT(u.tail(30).cwiseAbs().maxCoeff(), 100.0 * u.head(u.size() - 30).cwiseAbs().maxCoeff());
}

// Issue 18 item 4: seed 000's trajectories without their 10 ms lead-in start moving at their
// first sample. Run as given (pad_references = false) the ΔF gain on trajectory two (basis rms
// over basis + ΔF rms) fell to a fraction of the lead-in one (the issue: 2.8× against 19×); with
// the padding the pipeline adds by itself it is within 2× of it, and the result says what was
// added and why.
TEST(PipelineTest, AReferenceThatStartsMovingIsPaddedAndDeltaFKeepsItsGain) {
  const AxisModel axis = dai_double_mass();
  auto gain_on_two = [&](double lead_in, bool pad, PipelinePadding* padding) {
    const Reference one = plan_fourth_order({0.06, 0.6, 30, 2000, 6e6, lead_in, 0.05}, 2e-4).reference;
    const Reference two = plan_fourth_order({0.06, 0.7, 25, 2500, 6e6, lead_in, 0.05}, 2e-4).reference;
    VirtualStage stage(axis.simulator);
    PipelineSpec spec;
    spec.search.d_max = 10;
    spec.search.m_max = 16;
    spec.search.n_max = 4;
    spec.search.pole_margin = 0.0;
    spec.pad_references = pad;
    const PipelineResult r = run_pipeline(axis, stage, one, {two}, spec, nullptr);
    if (padding) *padding = r.padding;
    double basis = 0, deltaf = 0;
    for (const auto& st : r.stages) {
      if (st.reference_index != 1) continue;
      if (st.name == "basis") basis = st.rms;
      if (st.name == "basis+deltaf") deltaf = st.rms;
    }
    return basis / deltaf;
  };
  PipelinePadding with_rest{}, without_rest{};
  const double reference_gain = gain_on_two(0.01, true, &with_rest);
  const double as_given = gain_on_two(0.0, false, nullptr);
  const double padded = gain_on_two(0.0, true, &without_rest);
  std::cout << "[ measured ] ΔF gain on trajectory two: with the lead-in " << reference_gain << ", without it as given " << as_given
            << ", padded " << padded << " (lead-in added " << without_rest.lead_in << " samples)\n";
  EXPECT_EQ(with_rest.lead_in, 0) << with_rest.reason;  // 10 ms of rest is enough: nothing added
  EXPECT_GT(without_rest.lead_in, 0);
  EXPECT_NE(without_rest.reason.find("samples at rest were added"), std::string::npos) << without_rest.reason;
  EXPECT_LT(as_given, 0.5 * reference_gain);  // the premise
  EXPECT_GT(padded, 0.5 * reference_gain);
  EXPECT_LT(padded, 2.0 * reference_gain);
}

// Issue 18 item 3, the pole margin: seed 000's search picks a ΔF with its pole at 0.99976 and a
// DC gain 27× the snap coefficient (stable on paper, fragile on a rig). With the default margin
// (|z| ≤ 1 − 1e-3) the pole stays within 0.999, the DC gain within 3× the snap coefficient, and
// basis + ΔF is still ≥ 4× below basis alone on both trajectories (measured 5.3× / 5.1×); the
// result reports both figures.
TEST(PipelineTest, TheDefaultPoleMarginKeepsDeltaFAwayFromTheUnitCircle) {
  const AxisModel axis = dai_double_mass();
  const Reference one = dai_trajectory(0.6, 30, 2000), two = dai_trajectory(0.7, 25, 2500);
  auto run = [&](double margin) {
    VirtualStage stage(axis.simulator);
    PipelineSpec spec;
    if (margin >= 0.0) spec.search.pole_margin = margin;
    return run_pipeline(axis, stage, one, {two}, spec, nullptr);
  };
  const PipelineResult paper = run(0.0), fragile_free = run(-1.0);
  EXPECT_GT(paper.deltaf_decision.pole_radius, 0.9997);
  EXPECT_GT(paper.deltaf_decision.dc_gain_relative_to_basis, 20.0);
  EXPECT_EQ(fragile_free.deltaf_decision.pole_margin, kDeltaFPoleMargin);
  EXPECT_LE(fragile_free.deltaf_decision.pole_radius, 1.0 - kDeltaFPoleMargin);
  EXPECT_LT(std::abs(fragile_free.deltaf_decision.dc_gain_relative_to_basis), 3.0);
  // The reported radius is the model's own: its A(z) has no root beyond it.
  EXPECT_NEAR(fragile_free.deltaf_decision.pole_radius, poly_roots(fragile_free.search.best_model.a).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(fragile_free.deltaf_decision.accepted) << fragile_free.deltaf_decision.reason;
  for (int ref : {0, 1}) {
    double basis = 0, deltaf = 0;
    for (const auto& s : fragile_free.stages) {
      if (s.reference_index != ref) continue;
      if (s.name == "basis") basis = s.rms;
      if (s.name == "basis+deltaf") deltaf = s.rms;
    }
    EXPECT_LT(deltaf, basis / 4.0) << "reference " << ref;
  }
}

// Issue 18 item 3: a ΔF that is worse than the basis alone is rejected, the basis is
// recommended, and the result says where. The generated loop of tests/core/plant_family seed 60
// (a 0.197 kg rigid mass behind an exact delay of 2 samples, PI + double lead + low-pass by
// Tustin at 138 µs): the ΔF fitted to the residual ILC signal (d ≤ 4, m ≤ 4, n ≤ 3) is worse than
// the basis alone on the training reference itself (5.7e-10 against 4.5e-10 m), as in the issue.
TEST(PipelineTest, ADeltaFWorseThanTheBasisIsRejectedAndTheBasisRecommended) {
  const testing::GeneratedLoop l = testing::build_loop(testing::draw_loop(60));
  ASSERT_TRUE(l.kept);
  const AxisModel axis{"generated", "", l.spec.sample_time_s, l.plant, l.feedback, FeedforwardStructure::kParallel,
                       VirtualStageConfig{l.plant, l.feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt}, "N", "m"};
  VirtualStage stage(axis.simulator);
  PipelineSpec spec;
  spec.ilc.max_iterations = 6;
  spec.search.d_max = 4;
  spec.search.m_max = 4;
  spec.search.n_max = 3;
  const PipelineResult r = run_pipeline(axis, stage, l.reference, {}, spec, nullptr);
  ASSERT_TRUE(r.basis_deltaf);
  double basis = 0, deltaf = 0;
  for (const auto& s : r.stages) {
    if (s.name == "basis") basis = s.rms;
    if (s.name == "basis+deltaf") deltaf = s.rms;
  }
  ASSERT_GT(deltaf, basis) << "the premise: this ΔF is worse than the basis alone";
  EXPECT_FALSE(r.deltaf_decision.accepted);
  EXPECT_EQ(r.recommended, "basis");
  EXPECT_NE(r.deltaf_decision.reason.find("not better than basis alone on the training reference"), std::string::npos)
      << r.deltaf_decision.reason;
  EXPECT_LE(r.deltaf_decision.pole_radius, 1.0 - kDeltaFPoleMargin);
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
  spec.methods = {"zpetc", "noilc", "basis_ls", "basis", "mdi", "mdi_ls"};
  const CompareResult c = compare_methods(axis, stage, {{&r2, 8}}, spec, nullptr);
  ASSERT_EQ(c.iterations.size(), 8u);
  const auto& last = c.iterations.back().rms;
  for (const auto& m : {"zpetc", "basis_ls", "basis", "mdi", "mdi_ls"}) EXPECT_LT(last.at("noilc"), last.at(m)) << m;
  EXPECT_LT(last.at("noilc"), 3e-9);  // within 3× the 1 nm noise floor
  // It converged: the last iterations are no worse than the third (no drift).
  EXPECT_LT(last.at("noilc"), c.iterations[2].rms.at("noilc"));
  for (const auto& m : {"mdi", "mdi_ls"}) EXPECT_LT(last.at(m), last.at("zpetc")) << m;
  // The numbers of docs/reproductions.md's Table 1 (RMS / max nm at iteration 8) to 10 %:
  // ZPETC 23.9 / 34.5, NOILC 1.60 / 5.7, basis LS 24.9 / 128, basis IV 95 / 741, MDI LS 2.81 / 23.3,
  // MDI IV 10.1 / 255.
  const std::map<std::string, std::pair<double, double>> table1{{"zpetc", {23.9, 34.5}},  {"noilc", {1.60, 5.7}},
                                                                {"basis_ls", {24.9, 128}}, {"basis", {95, 741}},
                                                                {"mdi_ls", {2.81, 23.3}},  {"mdi", {10.1, 255}}};
  for (const auto& [m, v] : table1) {
    EXPECT_NEAR(last.at(m) * 1e9, v.first, 0.1 * v.first) << m;
    EXPECT_NEAR(c.iterations.back().max_abs.at(m) * 1e9, v.second, 0.1 * v.second) << m;
  }
  // NOILC within the amplifier's ±5 V: W_u raised from 0 to 10⁻¹² ‖SP‖²_∞ (with W_u = 0 it asked
  // 330 V at the trial's end); it never asks more than ZPETC's 0.5 V and is never clipped.
  ASSERT_TRUE(c.noilc_choice.has_value());
  EXPECT_TRUE(c.noilc_choice->within);
  EXPECT_GT(c.noilc_weights.wu, 0.0);
  for (const auto& row : c.iterations) {
    EXPECT_LT(row.max_u.at("noilc"), 0.6) << "iteration " << row.iteration;
    EXPECT_EQ(row.saturated_samples.at("noilc"), 0) << "iteration " << row.iteration;
  }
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
  // docs/reproductions.md's Table 2 (RMS nm) to 10 %, and the maxima at iteration 15.
  const std::map<std::string, std::vector<double>> table2{// iterations 3, 5, 6, 10, 11, 15
                                                          {"zpetc", {17.9, 17.9, 23.9, 23.9, 23.9, 23.9}},
                                                          {"noilc", {2.56, 2.13, 59.4, 1.58, 161, 1.82}},
                                                          {"basis_ls", {46.2, 45.8, 53.4, 24.4, 24.3, 24.3}},
                                                          {"mdi_ls", {16.8, 7.02, 8.8, 2.82, 2.76, 2.74}},
                                                          {"mdi", {4.89, 7.45, 9.91, 9.7, 9.88, 10.3}}};
  const int rows[] = {2, 4, 5, 9, 10, 14};
  for (const auto& [m, v] : table2)
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(rms(rows[i], m) * 1e9, v[static_cast<std::size_t>(i)], 0.1 * v[static_cast<std::size_t>(i)]) << m << " iteration " << rows[i] + 1;
  const std::map<std::string, double> max15{{"zpetc", 36.1}, {"noilc", 7.03}, {"basis_ls", 124}, {"mdi_ls", 26}, {"mdi", 259}};
  for (const auto& [m, v] : max15) EXPECT_NEAR(c.iterations[14].max_abs.at(m) * 1e9, v, 0.1 * v) << m;
  // The fixed inverse does not learn: its error depends on the reference only.
  EXPECT_NEAR(rms(6, "zpetc"), rms(8, "zpetc"), 0.02 * rms(6, "zpetc"));
  EXPECT_EQ(c.controllers.count("mdi_ls"), 1u);
  EXPECT_EQ(c.controllers.at("mdi_ls").kind(), "mdi");
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}}, CompareSpec{{"zpetc", "lqr"}, {}, 4}, nullptr); }, "methods", "lqr"));
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}}, CompareSpec{{"mdi", "mdi"}, {}, 4}, nullptr); }, "methods", "twice"));
  const Reference shorter = triangle_reference({0.1, 2e-6, 1, 0.01, 0.03}, T);
  EXPECT_TRUE(throws_invalid([&] { compare_methods(axis, stage, {{&r1, 1}, {&shorter, 1}}, CompareSpec{{"noilc"}, {}, 4}, nullptr); }, "schedule"));
}

// Seed 003's simulation case on boeren-two-mass (σ = 2 mrad): ten random fourth-order references,
// the reference changing after every iteration (r 12–14 rad, v 9–10 rad/s, a 9–10 rad/s², j 23–25
// rad/s³ as read from the paper's garbled units; snap 200 rad/s⁴ chosen; seeded), n = 4. The
// paper: "for C1, C3 and C4 the curves are smooth from i = 2 to i = 10, whereas the curves with C2
// shake fiercely". Measured: ZPETC, the IV basis and MDI at the 2 mrad noise floor (1.98–2.09) from
// iteration 2 on; NOILC 2.7, 9.0, 3.5, 15, 14, 6.3, 3.3, 16, 12 mrad. "C4 superior to C3" does not
// show: the true plant is the nominal one and these slow moves hardly excite the 16 / 29 Hz modes,
// so both sit at the noise floor. NOILC's W_u is chosen with the sensor noise in the prediction
// (ρ = 10⁻⁵); without it (ρ = 10⁻¹²) NOILC learned the noise and drove the ±10 N m motor into its
// limit within two iterations.
TEST(CompareTest, Seed003SimulationCaseOnTheTwoMass) {
  const AxisModel axis = boeren_two_mass();
  const double T = axis.sample_time_s;
  std::mt19937_64 rng(3);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::vector<FourthOrderSpec> specs;
  for (int i = 0; i < 10; ++i) specs.push_back({uniform(12, 14), uniform(9, 10), uniform(9, 10), uniform(23, 25), 200.0, 0.05, 0.5});
  Eigen::Index N = 0;
  for (const auto& s : specs) N = std::max(N, plan_fourth_order(s, T).reference.length());
  std::vector<Reference> refs;  // padded at rest to one length (NOILC carries its signal over)
  for (FourthOrderSpec s : specs) {
    s.dwell_s += static_cast<double>(N - plan_fourth_order(s, T).reference.length()) * T;
    refs.push_back(plan_fourth_order(s, T).reference);
  }
  std::vector<ScheduleEntry> schedule;
  for (const Reference& r : refs) schedule.push_back({&r, 1});
  VirtualStage stage(axis.simulator);
  CompareSpec spec;
  spec.methods = {"zpetc", "noilc", "iv", "mdi"};
  const CompareResult c = compare_methods(axis, stage, schedule, spec, nullptr);
  ASSERT_EQ(c.iterations.size(), 10u);
  double noilc_max = 0.0, noilc_min = 1e300;
  int mdi_at_floor = 0;
  for (std::size_t i = 1; i < 10; ++i) {
    const auto& row = c.iterations[i];
    for (const char* m : {"zpetc", "iv"}) EXPECT_NEAR(row.rms.at(m), 2.0e-3, 0.2e-3) << m << " iteration " << i + 1;
    // MDI's update is ill-conditioned here: Z̃ᵀR has a condition number of 2.4e5 … 5.2e9 (the
    // four instruments are the reference delayed by 1 … 4 samples). Two realizations of the same
    // G₀ (Markov parameters equal to 1e-15) give θ that differ enough for iteration 3 to reach
    // 4.1 mrad with the state-space G₀ against 2.09 with the zpk-realized one (measured); every
    // other iteration is at the noise floor with both.
    EXPECT_LT(row.rms.at("mdi"), 2.5 * 2.0e-3) << "mdi iteration " << i + 1;
    if (std::abs(row.rms.at("mdi") - 2.0e-3) <= 0.2e-3) ++mdi_at_floor;
    noilc_max = std::max(noilc_max, row.rms.at("noilc"));
    noilc_min = std::min(noilc_min, row.rms.at("noilc"));
    for (const auto& [m, n] : row.saturated_samples) EXPECT_EQ(n, 0) << m << " iteration " << i + 1;
  }
  EXPECT_GE(mdi_at_floor, 8);
  EXPECT_GT(noilc_max, 5.0 * 2.0e-3);   // it shakes …
  EXPECT_GT(noilc_max, 3.0 * noilc_min);
  EXPECT_LT(noilc_max, 0.5 * c.iterations[0].rms.at("noilc"));  // … but stays below feedback alone
  ASSERT_TRUE(c.noilc_choice.has_value());
  EXPECT_NEAR(c.noilc_choice->relative_wu, 1e-5, 1e-17);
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
  // The reference is at rest after its end: held, not stepped to zero, under the preview.
  const Signal held = f.apply(r.position, SignalExtension::kHoldLast);
  EXPECT_LT((z.feedforward(r).samples() - held.samples()).norm(), 1e-12 * held.samples().norm());
  EXPECT_TRUE(throws_invalid([&] { FeedforwardController::model_inverse("lqg", f); }, "kind"));
  MdiController m{mdi_model_part(axis.plant), Eigen::Vector4d(1e6, 2e6, -1e6, 0.5e6)};
  const FeedforwardController c = FeedforwardController::mdi(m);
  EXPECT_LT((c.feedforward(r).samples() - m.feedforward(r.position).samples()).norm(), 1e-12 * m.feedforward(r.position).samples().norm());
}

}  // namespace
}  // namespace fftune
