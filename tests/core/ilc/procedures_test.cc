#include "core/ilc/procedures.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/star.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

// Seed 002 sec. VI on bristow-pkm with the star: the bandwidth search finds Ω*_LTI (the paper:
// 300 Hz convergent, 360 Hz unstable), and the LTV Q lowers the peak error further (Table II:
// feedback → ILC1 ≈ −91 %, ILC1 → ILC2 ≈ −60 %).
class Seed002Story : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    axis_ = new AxisModel(bristow_pkm());
    star_ = new Reference(star_reference(StarSpec{}, axis_->sample_time_s));
    VirtualStage stage(axis_->simulator);
    LtvTuningSpec spec;
    spec.search.start_hz = 100.0;
    spec.search.step_hz = 50.0;
    result_ = new LtvTuningResult(ltv_q_tuning(*axis_, stage, *star_, spec));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete star_;
    delete axis_;
  }
  static AxisModel* axis_;
  static Reference* star_;
  static LtvTuningResult* result_;
};
AxisModel* Seed002Story::axis_ = nullptr;
Reference* Seed002Story::star_ = nullptr;
LtvTuningResult* Seed002Story::result_ = nullptr;

TEST_F(Seed002Story, BandwidthSearchFindsAFewHundredHertz) {
  ASSERT_TRUE(result_->search.has_value());
  EXPECT_EQ(result_->lti_bandwidth_hz, 300.0);
  const auto& steps = result_->search->steps;
  EXPECT_TRUE(steps[steps.size() - 2].converged);
  EXPECT_FALSE(steps.back().converged);  // the next step, 350 Hz, diverges
  EXPECT_EQ(steps.back().bandwidth_hz, 350.0);
}

// Seed 002 sec. IV-B-2 as the paper describes it: an excitation of all frequencies (a step on
// every axis) and each bandwidth iterated until convergence, against eq. 5 computed from the
// models (the frequency-domain condition max |Q| σ̄(I − γ P̂⁻¹ P) < 1 with the true plant). The
// fixed ten iterations of Seed002Story call 300 Hz convergent, as the paper found on its rig; here
// 300 Hz settles at iteration 3 and then grows past 10 % by iteration 11 (eq. 5: 1.30), while
// 250 Hz (eq. 5: 0.94) stays for ten more (and for sixty, measured): Ω*_LTI = 250 Hz, and every
// step converges exactly when eq. 5 says it does.
TEST(Seed002BandwidthSearch, AStepIteratedToConvergenceAgreesWithEq5) {
  const AxisModel axis = bristow_pkm();
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  VirtualStage stage(axis.simulator);
  BandwidthSearchSpec spec;
  spec.start_hz = 100.0;
  spec.step_hz = 50.0;
  spec.max_hz = 600.0;
  spec.excitation = SearchExcitation::kStep;
  spec.learning.iterations = 40;
  spec.learning.convergence_tolerance = 0.01;
  const BandwidthSearchResult r = q_bandwidth_search(axis, stage, star, spec);
  for (const auto& st : r.steps) {
    std::cout << "[ measured ] " << st.bandwidth_hz << " Hz: " << (st.converged ? "converged" : "not converged") << " after "
              << st.history.size() << " trials, eq. 5 " << st.eq5_max_product << ": " << st.reason << "\n";
    EXPECT_EQ(st.converged, st.eq5_max_product < 1.0) << st.bandwidth_hz << " Hz";
  }
  EXPECT_EQ(r.max_convergent_hz, 250.0);
  ASSERT_EQ(r.steps.size(), 5u);  // 100 … 300 Hz: the search stops at the first that does not converge
  EXPECT_NEAR(r.steps[3].eq5_max_product, 0.94, 0.01);
  EXPECT_NEAR(r.steps[4].eq5_max_product, 1.30, 0.01);
  EXPECT_GT(r.eq5_first_failure_hz, r.max_convergent_hz);  // σ̄(I − LP) alone: the Gaussian's skirt reaches past it
  // The excitation is a step of the star's range on every axis, at a tenth of its length.
  const Reference step = search_excitation(star, SearchExcitation::kStep);
  ASSERT_EQ(step.length(), star.length());
  const Eigen::Index at = std::max<Eigen::Index>(50, star.length() / 10);
  for (Eigen::Index c = 0; c < star.channels(); ++c) {
    EXPECT_EQ(step.position.samples()(at - 1, c), 0.0);
    EXPECT_NEAR(step.position.samples()(at, c), star.position.samples().col(c).maxCoeff() - star.position.samples().col(c).minCoeff(), 1e-15);
  }
}

TEST_F(Seed002Story, AlphaSegmentsAtTheOuterCornersAcrossAxes) {
  // Seed 002 Table I: one α-segment at each of the 5 outer corners of the star (where the
  // reference turns within a sample, |a| > 1 m/s²), combined over the axes: the 5 most energetic
  // segments are those corners, each within 1 ms and holding energy well above Ω*_LTI (its top
  // frequency above 2 Ω*_LTI). The rule errs towards extra segments (a missed corner costs ILC2
  // its gain; an extra one little): here one more, a single sample at 80.8 ms, weaker than every
  // corner (measured).
  const Eigen::VectorXd acc = star_->acceleration.samples().rowwise().norm();
  std::vector<double> corners;
  for (Eigen::Index k = 0; k < acc.size(); ++k) {
    const double t = static_cast<double>(k) * axis_->sample_time_s;
    if (acc(k) > 1.0 && (corners.empty() || t - corners.back() > 0.005)) corners.push_back(t);
  }
  ASSERT_EQ(corners.size(), 5u);
  std::vector<DetectedSegment> strongest = result_->alpha_segments;
  ASSERT_GE(strongest.size(), 5u);
  EXPECT_LE(strongest.size(), 7u);
  std::sort(strongest.begin(), strongest.end(), [](const auto& a, const auto& b) { return a.energy > b.energy; });
  strongest.resize(5);
  std::sort(strongest.begin(), strongest.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const DetectedSegment& s = strongest[i];
    EXPECT_NEAR(s.time_s, corners[i], 0.001) << "corner " << i;
    EXPECT_GT(s.peak_frequency_hz, result_->lti_bandwidth_hz) << "corner " << i;
    EXPECT_GT(s.frequency_hz, 2 * result_->lti_bandwidth_hz) << "corner " << i;
    EXPECT_LT(s.frequency_hz, 0.5 / axis_->sample_time_s) << "corner " << i;
  }
}

TEST_F(Seed002Story, LtiThenLtvQReduceThePeakErrorAsTable2) {
  // Table II: feedback → ILC1 −92 / −91 % (X / Y), ILC1 → ILC2 ≈ −60 %. Here −93.7 / −94.0 % and
  // −63 / −57 %: within 5 points of the paper's ILC1 row and 10 of its ILC2 row. The measured
  // maxima (docs/reproductions.md) within 10 %: feedback 2782 / 2708, ILC1 176 / 163,
  // ILC2 65 / 70 nm.
  const double paper_lti[] = {0.92, 0.91};
  const double fb_nm[] = {2782, 2708}, lti_nm[] = {176, 163}, ltv_nm[] = {65, 70};
  for (int axis : {0, 1}) {
    const double lti_reduction = 1.0 - result_->lti_max(axis) / result_->feedback_max(axis);
    const double ltv_reduction = 1.0 - result_->ltv_max(axis) / result_->lti_max(axis);
    EXPECT_NEAR(lti_reduction, paper_lti[axis], 0.05) << "axis " << axis;
    EXPECT_NEAR(ltv_reduction, 0.60, 0.10) << "axis " << axis;
    EXPECT_NEAR(result_->feedback_max(axis) * 1e9, fb_nm[axis], 0.1 * fb_nm[axis]) << "axis " << axis;
    EXPECT_NEAR(result_->lti_max(axis) * 1e9, lti_nm[axis], 0.1 * lti_nm[axis]) << "axis " << axis;
    EXPECT_NEAR(result_->ltv_max(axis) * 1e9, ltv_nm[axis], 0.1 * ltv_nm[axis]) << "axis " << axis;
  }
  // The profile: Ω_β below Ω*_LTI (10–20 %), Ω_α above it at every α-segment.
  EXPECT_LT(result_->profile.beta_hz, result_->lti_bandwidth_hz);
  EXPECT_GE(result_->profile.beta_hz, 0.7 * result_->lti_bandwidth_hz);
  ASSERT_FALSE(result_->profile.segments.empty());
  EXPECT_GT(result_->profile.segments[0].bandwidth_hz, result_->lti_bandwidth_hz);
  EXPECT_EQ(result_->profile_hz.size(), star_->length());
}

TEST(BandwidthSearch, CancelsThroughItsProgressCallbackAndRejectsBadSpecs) {
  const AxisModel axis = bristow_pkm();
  const Reference star = star_reference(StarSpec{}, axis.sample_time_s);
  VirtualStage stage(axis.simulator);
  BandwidthSearchSpec spec;
  EXPECT_THROW(q_bandwidth_search(axis, stage, star, spec, [](double, const std::string&) { return false; }), Cancelled);
  spec.step_hz = 0.0;
  EXPECT_TRUE(testing::throws_invalid([&] { q_bandwidth_search(axis, stage, star, spec); }, "step_hz"));
}

}  // namespace
}  // namespace fftune
