#include "core/ff/deltaf.h"

#include <gtest/gtest.h>

#include <functional>
#include <thread>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <unsupported/Eigen/Polynomials>

#include "core/ff/basis.h"
#include "core/ff/least_squares.h"
#include "core/ilc/learner.h"
#include "core/lti/transfer_function.h"
#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using testing::throws_invalid;

constexpr double kT = 2e-4;

// Seed 000 Table II: trajectory one (v 0.6, a 30, j 2000) and two (v 0.7, a 25, j 2500).
Reference trajectory(double v, double a, double j) { return plan_fourth_order({0.06, v, a, j, 6e6, 0.01, 0.05}, kT).reference; }

Eigen::VectorXd padded_noise(Eigen::Index zeros_before, Eigen::Index samples, Eigen::Index zeros_after, std::uint64_t seed) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(zeros_before + samples + zeros_after);
  x.segment(zeros_before, samples) = seeded_normal(samples, 1, seed);
  return x;
}

// Direct difference equation of ΔF = z^d B/A from zero state, then y[k] = g[k + d] (zero outside).
Eigen::VectorXd delta_f_loop(const Eigen::VectorXd& b, const Eigen::VectorXd& a, int d, const Eigen::VectorXd& x) {
  const Eigen::Index N = x.size();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 0; k < N; ++k) {
    double acc = 0.0;
    for (Eigen::Index i = 0; i < b.size(); ++i)
      if (k - i >= 0) acc += b(i) * x(k - i);
    for (Eigen::Index i = 1; i < a.size(); ++i)
      if (k - i >= 0) acc -= a(i) * g(k - i);
    g(k) = acc / a(0);
  }
  Eigen::VectorXd y = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 0; k < N; ++k)
    if (k + d >= 0 && k + d < N) y(k) = g(k + d);
  return y;
}

// ΔF(e^{jωT}) by the textbook formula e^{jωTd} Σ b_k e^{−jωTk} / Σ a_k e^{−jωTk}.
std::complex<double> delta_f_closed_form(const Eigen::VectorXd& b, const Eigen::VectorXd& a, int d, double f_hz, double T) {
  const double w = 2.0 * M_PI * f_hz * T;
  std::complex<double> B = 0.0, A = 0.0;
  for (Eigen::Index k = 0; k < b.size(); ++k) B += b(k) * std::exp(std::complex<double>(0.0, -w * static_cast<double>(k)));
  for (Eigen::Index k = 0; k < a.size(); ++k) A += a(k) * std::exp(std::complex<double>(0.0, -w * static_cast<double>(k)));
  return std::exp(std::complex<double>(0.0, w * d)) * B / A;
}

DeltaFModel make_model(int d, Eigen::VectorXd b, Eigen::VectorXd a, double T) {
  DeltaFModel m;
  m.d = d;
  m.b = std::move(b);
  m.a = std::move(a);
  m.sample_time_s = T;
  return m;
}

double relative_difference(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

// ---------------------------------------------------------------------------------------------
// The seed-000 pipeline on dai-double-mass, computed once per process: Tc-inversion ILC on
// trajectory one (6 iterations), acc/jerk/snap fit to its signal, then ILC again on top of that
// basis feedforward — the residual ILC signal that ΔF is fitted to (seed 000 sec. V-B).
struct DaiPipeline {
  AxisModel axis = dai_double_mass();
  Reference one = trajectory(0.6, 30.0, 2000.0);
  Reference two = trajectory(0.7, 25.0, 2500.0);
  LeastSquaresFit basis;
  Signal residual = Signal::zeros(0, 1, kT);
};

const DaiPipeline& dai() {
  static const DaiPipeline p = [] {
    DaiPipeline q;
    IlcSettings s;
    s.algorithm = IlcAlgorithm::kTcInversion;
    s.max_iterations = 6;
    s.convergence_tolerance = 1e-4;
    VirtualStage stage(q.axis.simulator);
    IlcLearner first(q.axis, q.one, s);
    run_ilc(first, stage, 6);
    const Eigen::MatrixXd Phi = basis_regressor(q.one, BasisSpec{}, 0);
    q.basis = least_squares(Phi, first.learned().channel(0), {"acceleration", "jerk", "snap"}, "reference");
    IlcLearner second(q.axis, q.one, s, Signal(Phi * q.basis.coefficients, kT));
    run_ilc(second, stage, 6);
    q.residual = second.learned();
    return q;
  }();
  return p;
}

// RMS tracking error of the dai virtual stage on r with the basis feedforward (+ ΔF if given).
double tracking_rms(const Reference& r, const DeltaFModel* delta_f) {
  const DaiPipeline& p = dai();
  Eigen::VectorXd u = basis_regressor(r, BasisSpec{}, 0) * p.basis.coefficients;
  if (delta_f) u += delta_f->apply(r.snap).channel(0);
  VirtualStage stage(p.axis.simulator);
  return error_metrics(stage.run({r.position, Signal(u, kT), std::nullopt}).e).rms(0);
}

// Candidate-by-candidate comparison of the fast search with the oracle.
void expect_same_search(const DeltaFSearchResult& fast, const DeltaFSearchResult& slow) {
  ASSERT_EQ(fast.candidates.size(), slow.candidates.size());
  int compared_outputs = 0;
  for (std::size_t i = 0; i < fast.candidates.size(); ++i) {
    const DeltaFCandidate& f = fast.candidates[i];
    const DeltaFCandidate& s = slow.candidates[i];
    SCOPED_TRACE("d=" + std::to_string(s.d) + " m=" + std::to_string(s.m) + " n=" + std::to_string(s.n));
    ASSERT_EQ(f.d, s.d);
    ASSERT_EQ(f.m, s.m);
    ASSERT_EQ(f.n, s.n);
    ASSERT_EQ(f.rank_deficient, s.rank_deficient);
    if (s.rank_deficient) continue;
    EXPECT_LT(relative_difference(f.equation_error_rms, s.equation_error_rms), 1e-9)
        << f.equation_error_rms << " vs " << s.equation_error_rms;
    EXPECT_EQ(f.stable, s.stable);
    EXPECT_EQ(f.stabilized, s.stabilized);
    EXPECT_EQ(std::isnan(f.output_error_rms), std::isnan(s.output_error_rms));
    if (std::isfinite(s.output_error_rms)) {
      EXPECT_LT(relative_difference(f.output_error_rms, s.output_error_rms), 1e-9)
          << f.output_error_rms << " vs " << s.output_error_rms;
      ++compared_outputs;
    }
  }
  EXPECT_GT(compared_outputs, 0);
  ASSERT_EQ(fast.found, slow.found);
  EXPECT_EQ(fast.best.d, slow.best.d);
  EXPECT_EQ(fast.best.m, slow.best.m);
  EXPECT_EQ(fast.best.n, slow.best.n);
  EXPECT_EQ(fast.stable_count, slow.stable_count);
  EXPECT_EQ(fast.unstable_count, slow.unstable_count);
  EXPECT_EQ(fast.rank_deficient_count, slow.rank_deficient_count);
  ASSERT_EQ(fast.best_per_d.size(), slow.best_per_d.size());
  for (std::size_t i = 0; i < fast.best_per_d.size(); ++i) {
    EXPECT_EQ(fast.best_per_d[i].m, slow.best_per_d[i].m) << "d index " << i;
    EXPECT_EQ(fast.best_per_d[i].n, slow.best_per_d[i].n) << "d index " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// (1) A target generated exactly by a known ΔF.

// ΔF = z² (0.5 + 0.3 z⁻¹) / (1 − 0.6 z⁻¹): zero at −0.6, pole at 0.6. (Not 0.5 − 0.3 z⁻¹: that
// zero cancels the pole and leaves the FIR 0.5 z², see FitOfAnOverParameterizedStructureIsRejected.)
const Eigen::Vector2d kTrueB(0.5, 0.3);
const Eigen::Vector2d kTrueA(1.0, -0.6);
constexpr int kTrueD = 2;

TEST(DeltaFTest, FitRecoversAKnownFilterFromARandomInput) {
  // The input is zero for the first d samples and long enough zero at the end for the filter's
  // tail to die out (0.6^300), so the difference equation holds at every sample of [0, N).
  const Eigen::VectorXd x = padded_noise(5, 700, 300, 21);
  const Eigen::VectorXd t = delta_f_loop(kTrueB, kTrueA, kTrueD, x);
  const DeltaFModel fit = fit_deltaf(Signal(t, 1e-3), Signal(x, 1e-3), DeltaFInput::kAcceleration, kTrueD, 1, 1);
  EXPECT_EQ(fit.d, kTrueD);
  EXPECT_EQ(fit.m(), 1);
  EXPECT_EQ(fit.n(), 1);
  ASSERT_EQ(fit.b.size(), 2);
  ASSERT_EQ(fit.a.size(), 2);
  EXPECT_NEAR(fit.b(0), 0.5, 1e-8);
  EXPECT_NEAR(fit.b(1), 0.3, 1e-8);
  EXPECT_EQ(fit.a(0), 1.0);
  EXPECT_NEAR(fit.a(1), -0.6, 1e-8);
  EXPECT_EQ(fit.input, DeltaFInput::kAcceleration);
  EXPECT_DOUBLE_EQ(fit.sample_time_s, 1e-3);
  EXPECT_FALSE(fit.stabilized);
  EXPECT_TRUE(fit.is_stable());
}

TEST(DeltaFTest, SearchOnAnExactTargetPicksTheGeneratingStructure) {
  // Driven by the planned snap of trajectory one (at rest before and after the move).
  const Reference r = trajectory(0.6, 30.0, 2000.0);
  const Signal target(delta_f_loop(kTrueB * 1e-6, kTrueA, kTrueD, r.snap.channel(0)), kT);
  DeltaFSearchSpec spec;
  spec.d_max = 4;
  spec.m_max = 4;
  spec.n_max = 3;
  const DeltaFSearchResult result = search_deltaf(target, r.snap, DeltaFInput::kSnap, spec);
  ASSERT_TRUE(result.found);
  EXPECT_EQ(result.candidates.size(), 5u * 5u * 4u);
  EXPECT_LT(result.best.output_error_rms, 1e-10 * result.target_rms);

  // The generating structure itself fits exactly, in both criteria.
  const auto exact = std::find_if(result.candidates.begin(), result.candidates.end(), [](const DeltaFCandidate& c) {
    return c.d == kTrueD && c.m == 1 && c.n == 1;
  });
  ASSERT_NE(exact, result.candidates.end());
  EXPECT_TRUE(exact->stable);
  EXPECT_LT(exact->equation_error_rms, 1e-10 * result.target_rms);
  EXPECT_LT(exact->output_error_rms, 1e-10 * result.target_rms);

  // Equivalent exact structures (d = 3, m = 2, b₀ = 0; m = 2, b₂ = 0; …) tie at rounding level
  // with the generating one, which has the fewest parameters among them and wins.
  EXPECT_EQ(result.best.d, kTrueD);
  EXPECT_EQ(result.best.m, 1);
  EXPECT_EQ(result.best.n, 1);
  // And it is the generating filter, in coefficients and as z^d B/A on the unit circle.
  const DeltaFModel& best = result.best_model;
  EXPECT_EQ(best.d, kTrueD);
  ASSERT_EQ(best.b.size(), 2);
  ASSERT_EQ(best.a.size(), 2);
  EXPECT_NEAR(best.b(0), 0.5e-6, 1e-8 * 0.5e-6);
  EXPECT_NEAR(best.b(1), 0.3e-6, 1e-8 * 0.5e-6);
  EXPECT_NEAR(best.a(1), -0.6, 1e-8);
  EXPECT_TRUE(best.is_stable());
  EXPECT_FALSE(best.stabilized);
  EXPECT_EQ(best.input, DeltaFInput::kSnap);
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(25, 1.0, 2400.0);
  const Eigen::VectorXcd H = best.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> truth = delta_f_closed_form(kTrueB * 1e-6, kTrueA, kTrueD, f(i), kT);
    EXPECT_LT(std::abs(H(i) - truth), 1e-7 * std::abs(truth)) << f(i) << " Hz";
  }
  // A ΔF needs its forward shift: with d < 2 no causal B/A reproduces the target.
  for (const DeltaFCandidate& c : result.best_per_d) {
    if (c.d < kTrueD) EXPECT_GT(c.output_error_rms, 1e-3 * result.target_rms) << "d = " << c.d;
    else EXPECT_LT(c.output_error_rms, 1e-10 * result.target_rms) << "d = " << c.d;
  }
}

TEST(DeltaFTest, SearchResultListsEveryCandidateInOrderWithConsistentCounts) {
  const Reference r = trajectory(0.6, 30.0, 2000.0);
  const Eigen::VectorXd x = r.snap.channel(0);
  const Signal target(delta_f_loop(kTrueB * 1e-6, kTrueA, kTrueD, x) + 1e-3 * seeded_normal(x.size(), 1, 5), kT);
  DeltaFSearchSpec spec{-1, 3, 1, 4, 0, 2, UnstableCandidates::kExclude};
  const DeltaFSearchResult result = search_deltaf(target, r.snap, DeltaFInput::kSnap, spec);
  ASSERT_EQ(result.candidates.size(), 5u * 4u * 3u);
  std::size_t i = 0;
  for (int d = -1; d <= 3; ++d)
    for (int n = 0; n <= 2; ++n)
      for (int m = 1; m <= 4; ++m, ++i) {
        EXPECT_EQ(result.candidates[i].d, d);
        EXPECT_EQ(result.candidates[i].n, n);
        EXPECT_EQ(result.candidates[i].m, m);
      }
  EXPECT_EQ(result.stable_count + result.unstable_count + result.rank_deficient_count, 60);
  ASSERT_EQ(result.best_per_d.size(), 5u);
  ASSERT_EQ(result.best_equation_error_per_d.size(), 5u);
  double best_seen = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(result.best_per_d[static_cast<std::size_t>(k)].d, k - 1);
    // best_per_d is the minimum output error over the ranked candidates of that d.
    double min_out = std::numeric_limits<double>::infinity(), min_eq = min_out;
    for (const DeltaFCandidate& c : result.candidates) {
      if (c.d != k - 1) continue;
      if (c.ranked()) min_out = std::min(min_out, c.output_error_rms);
      if (!c.rank_deficient) min_eq = std::min(min_eq, c.equation_error_rms);
    }
    // (ties within 1e-12 relative go to fewer parameters)
    EXPECT_NEAR(result.best_per_d[static_cast<std::size_t>(k)].output_error_rms, min_out, 1e-12 * min_out);
    EXPECT_EQ(result.best_equation_error_per_d[static_cast<std::size_t>(k)].equation_error_rms, min_eq);
    best_seen = std::min(best_seen, min_out);
  }
  EXPECT_NEAR(result.best.output_error_rms, best_seen, 1e-12 * best_seen);
  EXPECT_NEAR(result.target_rms, target.samples().norm() / std::sqrt(static_cast<double>(target.length())), 1e-15);
  EXPECT_NE(result.selection_rule.find("output error"), std::string::npos);
  EXPECT_NE(result.selection_rule.find("excluded"), std::string::npos);
  // best_model is the winner refitted: running it reproduces the winner's output error.
  const Eigen::VectorXd y = result.best_model.apply(r.snap).channel(0);
  EXPECT_NEAR(std::sqrt((target.channel(0) - y).squaredNorm() / static_cast<double>(y.size())), result.best.output_error_rms,
              1e-9 * result.best.output_error_rms);
  EXPECT_EQ(result.best_model.d, result.best.d);
  EXPECT_EQ(result.best_model.m(), result.best.m);
  EXPECT_EQ(result.best_model.n(), result.best.n);
}

// The search scores each candidate with its own filter kernel (FIR part, then the recursion of A);
// the controller runs DeltaFModel::apply. Both are the same filter: every stable candidate's
// output error equals the RMS of t − apply(x) of the candidate refitted, for shifts of both signs.
TEST(DeltaFTest, ScoredOutputErrorIsThatOfTheFilterAsTheControllerRunsIt) {
  const Reference r = trajectory(0.6, 30.0, 2000.0);
  const Eigen::VectorXd x = r.snap.channel(0);
  const Signal target(delta_f_loop(kTrueB * 1e-6, kTrueA, kTrueD, x) + 1e-3 * seeded_normal(x.size(), 1, 9), kT);
  const DeltaFSearchSpec spec{-3, 4, 0, 5, 0, 4, UnstableCandidates::kExclude};
  const DeltaFSearchResult result = search_deltaf(target, r.snap, DeltaFInput::kSnap, spec);
  int checked = 0;
  for (const DeltaFCandidate& c : result.candidates) {
    if (!c.ranked()) continue;
    const Eigen::VectorXd y = fit_deltaf(target, r.snap, DeltaFInput::kSnap, c.d, c.m, c.n).apply(r.snap).channel(0);
    const double expected = std::sqrt((target.channel(0) - y).squaredNorm() / static_cast<double>(y.size()));
    EXPECT_NEAR(c.output_error_rms, expected, 1e-10 * expected) << "d " << c.d << " m " << c.m << " n " << c.n;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// The per-d tasks may run on any threads in any order: two threads taking the d values from the
// top down give the very same result as one after another.
TEST(DeltaFTest, SearchResultDoesNotDependOnHowItsTasksRun) {
  const DaiPipeline& p = dai();
  DeltaFSearchSpec spec;
  spec.d_max = 6;
  spec.m_max = 8;
  spec.n_max = 5;
  const DeltaFSearchResult sequential = search_deltaf(p.residual, p.one.snap, DeltaFInput::kSnap, spec);
  int calls = 0;
  spec.parallel_for = [&calls](int count, const std::function<void(int)>& task) {
    ++calls;
    std::thread odd([&] {
      for (int i = count - 1; i >= 0; --i)
        if (i % 2) task(i);
    });
    for (int i = count - 1; i >= 0; --i)
      if (i % 2 == 0) task(i);
    odd.join();
  };
  const DeltaFSearchResult parallel = search_deltaf(p.residual, p.one.snap, DeltaFInput::kSnap, spec);
  EXPECT_EQ(calls, 1);
  ASSERT_EQ(parallel.candidates.size(), sequential.candidates.size());
  for (std::size_t i = 0; i < sequential.candidates.size(); ++i) {
    const DeltaFCandidate &a = sequential.candidates[i], &b = parallel.candidates[i];
    EXPECT_EQ(a.d, b.d);
    EXPECT_EQ(a.m, b.m);
    EXPECT_EQ(a.n, b.n);
    EXPECT_EQ(a.stable, b.stable);
    if (a.ranked()) {
      EXPECT_EQ(a.output_error_rms, b.output_error_rms);  // bit for bit
    }
  }
  EXPECT_EQ(parallel.best.d, sequential.best.d);
  EXPECT_EQ(parallel.best.m, sequential.best.m);
  EXPECT_EQ(parallel.best.n, sequential.best.n);
}

// ---------------------------------------------------------------------------------------------
// (2) The fast search against the slow oracle.

TEST(DeltaFTest, FastSearchEqualsTheIndependentOracleOnTheDaiResidual) {
  const DaiPipeline& p = dai();
  DeltaFSearchSpec spec;
  spec.d_max = 5;
  spec.m_max = 6;
  spec.n_max = 6;
  for (UnstableCandidates policy : {UnstableCandidates::kExclude, UnstableCandidates::kReflectPoles}) {
    SCOPED_TRACE(policy == UnstableCandidates::kExclude ? "exclude" : "reflect poles");
    spec.unstable = policy;
    const DeltaFSearchResult fast = search_deltaf(p.residual, p.one.snap, DeltaFInput::kSnap, spec);
    const DeltaFSearchResult slow = search_deltaf_independent(p.residual, p.one.snap, DeltaFInput::kSnap, spec);
    expect_same_search(fast, slow);
    EXPECT_GT(fast.unstable_count, 0);  // the comparison covers unstable candidates too
    EXPECT_GT(fast.stable_count, 0);
  }
}

TEST(DeltaFTest, FastSearchEqualsTheIndependentOracleOnANoisyTargetWithNegativeShifts) {
  // A 3rd-order "residual" driven by the acceleration, plus 5 % white noise.
  const Reference r = trajectory(0.7, 25.0, 2500.0);
  const Eigen::VectorXd x = r.acceleration.channel(0);
  const Eigen::Vector4d b(0.02, -0.05, 0.04, -0.01);
  const Eigen::Vector4d a(1.0, -1.2, 0.5, -0.06);
  Eigen::VectorXd t = delta_f_loop(b, a, 3, x);
  t += 0.05 * std::sqrt(t.squaredNorm() / static_cast<double>(t.size())) * seeded_normal(t.size(), 1, 77);
  const DeltaFSearchSpec spec{-2, 5, 0, 6, 0, 6, UnstableCandidates::kReflectPoles};
  const DeltaFSearchResult fast = search_deltaf(Signal(t, kT), r.acceleration, DeltaFInput::kAcceleration, spec);
  const DeltaFSearchResult slow = search_deltaf_independent(Signal(t, kT), r.acceleration, DeltaFInput::kAcceleration, spec);
  expect_same_search(fast, slow);
  EXPECT_EQ(fast.best_model.input, DeltaFInput::kAcceleration);
}

// ---------------------------------------------------------------------------------------------
// (3) Seed 000 on the dai-double-mass preset.

TEST(DeltaFTest, DaiPipelineBasisCoefficientsMatchAnIndependentFitAndThePaper) {
  const LeastSquaresFit& fit = dai().basis;
  // An independent numpy implementation of the same pipeline (same preset, trajectory, ILC)
  // gave 24.9997 kg, 0.009934 kg s, 2.127e-6 kg s²; tolerances are half a unit of its last
  // printed digit plus the ILC's own convergence (≈ 1e-4 relative).
  EXPECT_NEAR(fit.coefficients(0), 24.9997, 3e-4);
  EXPECT_NEAR(fit.coefficients(1), 0.009934, 3e-6);
  EXPECT_NEAR(fit.coefficients(2), 2.127e-6, 3e-9);
  // Seed 000 sec. V-A reports 25 kg, 0.01 kg s, 2.16e-6 kg s². Acceleration and jerk agree to
  // 0.01 % and 1 %. The snap coefficient is 1.5 % below the paper's, and both are far below the
  // 3.25e-6 of the continuous-time formula of sec. IV: Remark 2 attributes that gap to the Padé
  // approximation of the delay and to the higher-order terms the ILC signal contains, which the
  // snap column absorbs in proportions that depend on the feedback loop and on the learned
  // signal — so only the paper's first two digits can be expected.
  EXPECT_NEAR(fit.coefficients(0), 25.0, 0.01);
  EXPECT_NEAR(fit.coefficients(1), 0.01, 1e-4);
  EXPECT_NEAR(fit.coefficients(2), 2.16e-6, 0.05e-6);
  EXPECT_LT(fit.coefficients(2), 0.7 * 3.25e-6);
  EXPECT_LT(fit.condition_number, 2.0);  // measured 1.19: the planned derivatives are nearly orthogonal
}

TEST(DeltaFTest, DaiPipelineSearchCurveFallsWithTheForwardShiftAndImprovesTracking) {
  const DaiPipeline& p = dai();
  // Seed 000's default search: d 0…15, m 0…20, n 0…20 (7056 candidates).
  const DeltaFSearchResult result = search_deltaf(p.residual, p.one.snap, DeltaFInput::kSnap, DeltaFSearchSpec{});
  ASSERT_TRUE(result.found);
  ASSERT_EQ(result.candidates.size(), 16u * 21u * 21u);
  ASSERT_EQ(result.best_per_d.size(), 16u);
  EXPECT_GT(result.stable_count, 1000);
  EXPECT_GT(result.unstable_count, 1000);

  // Seed 000 Fig. 8a and sec. VII-B: the best fit improves as the forward shift makes the
  // inverse dynamics causal, then stays flat. Measured (RMS output error, N): d 0…3 0.198,
  // 0.107, 0.072, 0.0147; d 4 0.056 (one non-monotone step); d ≥ 5 between 0.0043 and 0.0082.
  // Asserted: strictly falling over d = 0…3; every d ≥ 5 at least 20× better than d = 0 and better
  // than every d ≤ 4; flat for d ≥ 5 (max / min < 2.5).
  std::vector<double> e;
  for (const DeltaFCandidate& c : result.best_per_d) {
    ASSERT_TRUE(c.ranked()) << "d = " << c.d;
    EXPECT_TRUE(c.stable) << "d = " << c.d;
    e.push_back(c.output_error_rms);
  }
  for (int d = 1; d <= 3; ++d) EXPECT_LT(e[static_cast<std::size_t>(d)], e[static_cast<std::size_t>(d - 1)]) << "d = " << d;
  const double worst_low = *std::min_element(e.begin(), e.begin() + 5);
  const double flat_min = *std::min_element(e.begin() + 5, e.end());
  const double flat_max = *std::max_element(e.begin() + 5, e.end());
  EXPECT_LT(flat_max, e[0] / 20.0);
  EXPECT_LT(flat_max, worst_low);
  EXPECT_LT(flat_max, 2.5 * flat_min);
  EXPECT_GE(result.best.d, 5);
  EXPECT_NEAR(result.best.output_error_rms, flat_min, 1e-12 * flat_min);
  EXPECT_LT(result.best.output_error_rms, 0.01 * result.target_rms);  // ≈ 0.56 % of the residual ILC signal

  // What the least squares alone would pick: the largest model (m = n = 20) for every d, and it
  // is unstable — why the search ranks stable candidates by output error instead.
  for (const DeltaFCandidate& c : result.best_equation_error_per_d) {
    EXPECT_EQ(c.m, 20) << "d = " << c.d;
    EXPECT_EQ(c.n, 20) << "d = " << c.d;
    EXPECT_FALSE(c.stable) << "d = " << c.d;
    EXPECT_LT(c.equation_error_rms, result.best.equation_error_rms);
  }

  // Tracking with the tuned feedforward: basis alone leaves ≈ 12 nm RMS; basis + ΔF ≈ 0.65 nm on
  // trajectory one and, ΔF being model-based, also on trajectory two, which it never saw
  // (seed 000 Fig. 9).
  ASSERT_TRUE(result.best_model.is_stable());
  for (const Reference* r : {&p.one, &p.two}) {
    const double basis = tracking_rms(*r, nullptr);
    const double with_delta_f = tracking_rms(*r, &result.best_model);
    EXPECT_LT(basis, 50e-9);
    EXPECT_LT(with_delta_f, 0.1 * basis) << "basis " << basis << " m, basis + ΔF " << with_delta_f << " m";
  }
}

// ---------------------------------------------------------------------------------------------
// (4) Unstable candidates.

// The bounded (anticausal) solution of t[k] − 1.25 t[k−1] = x[k]: the target of an unstable
// G = 1/(1 − 1.25 z⁻¹), the kind of fit a non-minimum-phase loop zero produces.
Eigen::VectorXd anticausal_target(const Eigen::VectorXd& x) {
  Eigen::VectorXd t = Eigen::VectorXd::Zero(x.size());
  for (Eigen::Index k = x.size() - 1; k >= 1; --k) t(k - 1) = 0.8 * (t(k) - x(k));
  return t;
}

TEST(DeltaFTest, AnUnstableFitIsExcludedByDefault) {
  const Eigen::VectorXd x = padded_noise(200, 600, 10, 31);
  const Signal target(anticausal_target(x), 1e-3), input(x, 1e-3);
  const DeltaFModel fit = fit_deltaf(target, input, DeltaFInput::kSnap, 0, 0, 1);
  EXPECT_NEAR(fit.a(1), -1.25, 1e-8);  // the equation error recovers the unstable pole
  EXPECT_NEAR(fit.b(0), 1.0, 1e-8);
  EXPECT_FALSE(fit.is_stable());

  const DeltaFSearchResult r = search_deltaf(target, input, DeltaFInput::kSnap, {0, 0, 0, 0, 1, 1, UnstableCandidates::kExclude});
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.candidates[0].stable);
  EXPECT_FALSE(r.candidates[0].ranked());
  EXPECT_TRUE(std::isnan(r.candidates[0].output_error_rms));
  EXPECT_LT(r.candidates[0].equation_error_rms, 1e-10 * r.target_rms);
  EXPECT_EQ(r.unstable_count, 1);
  ASSERT_EQ(r.best_per_d.size(), 1u);
  EXPECT_TRUE(std::isnan(r.best_per_d[0].output_error_rms));
}

TEST(DeltaFTest, ReflectingPolesGivesAStableFilterWithTheSameMagnitudeAndStaticGain) {
  const Eigen::VectorXd x = padded_noise(200, 600, 10, 31);
  const Signal target(anticausal_target(x), 1e-3), input(x, 1e-3);
  const DeltaFSearchResult r =
      search_deltaf(target, input, DeltaFInput::kSnap, {0, 0, 0, 0, 1, 1, UnstableCandidates::kReflectPoles});
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.best.stable);  // of the fitted A
  EXPECT_TRUE(r.best.stabilized);
  EXPECT_TRUE(std::isfinite(r.best.output_error_rms));
  const DeltaFModel& m = r.best_model;
  EXPECT_TRUE(m.stabilized);
  EXPECT_TRUE(m.is_stable());
  // 1/(1 − 1.25 z⁻¹) → pole 0.8 = 1/1.25, gain rescaled to keep G(1) = −4: −0.8/(1 − 0.8 z⁻¹).
  ASSERT_EQ(m.a.size(), 2);
  EXPECT_NEAR(m.a(1), -0.8, 1e-8);
  EXPECT_NEAR(m.b(0), -0.8, 1e-8);
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(30, 0.0, 490.0);
  const Eigen::VectorXcd H = m.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> unstable = delta_f_closed_form(Eigen::VectorXd::Ones(1), Eigen::Vector2d(1.0, -1.25), 0, f(i), 1e-3);
    EXPECT_NEAR(std::abs(H(i)), std::abs(unstable), 1e-8 * std::abs(unstable)) << f(i) << " Hz";
  }
  EXPECT_NEAR(H(0).real(), -4.0, 1e-8);
  // The output error is that of the stabilized filter as it runs.
  const Eigen::VectorXd y = m.apply(input).channel(0);
  EXPECT_NEAR(std::sqrt((target.channel(0) - y).squaredNorm() / static_cast<double>(y.size())), r.best.output_error_rms,
              1e-9 * r.best.output_error_rms);
}

TEST(DeltaFTest, PoliciesRankTheSameStableCandidatesAndOnlyReflectRanksUnstableOnes) {
  const Eigen::VectorXd x = padded_noise(200, 600, 10, 41);
  Eigen::VectorXd t = anticausal_target(x);
  t += 1e-3 * t.norm() / std::sqrt(static_cast<double>(t.size())) * seeded_normal(t.size(), 1, 42);
  const Signal target(t, 1e-3), input(x, 1e-3);
  DeltaFSearchSpec spec{0, 2, 0, 3, 0, 3, UnstableCandidates::kExclude};
  const DeltaFSearchResult ex = search_deltaf(target, input, DeltaFInput::kSnap, spec);
  spec.unstable = UnstableCandidates::kReflectPoles;
  const DeltaFSearchResult re = search_deltaf(target, input, DeltaFInput::kSnap, spec);
  ASSERT_EQ(ex.candidates.size(), re.candidates.size());
  int unstable = 0;
  for (std::size_t i = 0; i < ex.candidates.size(); ++i) {
    const DeltaFCandidate& a = ex.candidates[i];
    const DeltaFCandidate& b = re.candidates[i];
    ASSERT_FALSE(a.rank_deficient);
    EXPECT_EQ(a.equation_error_rms, b.equation_error_rms);
    EXPECT_EQ(a.stable, b.stable);
    if (a.stable) {
      EXPECT_EQ(a.output_error_rms, b.output_error_rms);
      EXPECT_FALSE(a.stabilized);
      EXPECT_FALSE(b.stabilized);
    } else {
      ++unstable;
      EXPECT_FALSE(a.ranked());
      EXPECT_TRUE(std::isnan(a.output_error_rms));
      EXPECT_TRUE(b.ranked());
      EXPECT_TRUE(b.stabilized);
    }
  }
  EXPECT_GT(unstable, 0);
  EXPECT_EQ(ex.unstable_count, unstable);
  EXPECT_EQ(re.unstable_count, unstable);
  ASSERT_TRUE(ex.found);
  EXPECT_TRUE(ex.best.stable);
  ASSERT_TRUE(re.found);
  EXPECT_LE(re.best.output_error_rms, ex.best.output_error_rms);  // ranks a superset
  EXPECT_TRUE(re.best_model.is_stable());
  EXPECT_NE(re.selection_rule.find("reflecting"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// (5) The Schur–Cohn test against the roots.

// Max |root| of a = (1, a_1 … a_n) from Eigen's companion-matrix solver (ascending coefficients).
double max_root_modulus(const Eigen::VectorXd& a) {
  if (a.size() == 1) return 0.0;
  Eigen::PolynomialSolver<double, Eigen::Dynamic> solver;
  solver.compute(Eigen::VectorXd(a.reverse()));
  return solver.roots().cwiseAbs().maxCoeff();
}

// (1, a_1 … a_n) of ∏(z − r_i).
Eigen::VectorXd monic_from_roots(const std::vector<std::complex<double>>& roots) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Ones(1);
  for (const std::complex<double>& r : roots) {
    Eigen::VectorXcd next = Eigen::VectorXcd::Zero(c.size() + 1);
    next.head(c.size()) = c;
    next.tail(c.size()) -= r * c;
    c = next;
  }
  return c.real();
}

TEST(SchurCohnTest, AgreesWithTheRootsOfRandomPolynomials) {
  // Random real coefficients of degree 1…12, scaled so that both verdicts are common.
  int stable = 0, total = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 12;
    Eigen::VectorXd a(n + 1);
    a(0) = 1.0;
    a.tail(n) = seeded_normal(n, 1, 500 + static_cast<std::uint64_t>(trial)) * (0.8 / std::sqrt(static_cast<double>(n)));
    const double rho = max_root_modulus(a);
    if (std::abs(rho - 1.0) < 1e-6) continue;  // too close to call with rounded roots
    EXPECT_EQ(schur_cohn_stable(a), rho < 1.0) << "trial " << trial << ", max |root| " << rho;
    stable += rho < 1.0;
    ++total;
  }
  EXPECT_GT(total, 380);
  EXPECT_GT(stable, total / 10);
  EXPECT_LT(stable, 9 * total / 10);
}

TEST(SchurCohnTest, AgreesWithPrescribedRootsOnAndNearTheUnitCircle) {
  using C = std::complex<double>;
  int cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Up to 8 roots: conjugate pairs and real roots of random radius in [0.3, 0.95], and one
    // "critical" root (pair) at radius 1 − ε or 1 + ε, ε = 1e-6 … 1e-3.
    const Eigen::VectorXd u = ((seeded_normal(12, 1, 9000 + static_cast<std::uint64_t>(trial)).array() * 0.5).tanh() * 0.5 + 0.5).matrix();
    std::vector<C> roots;
    const int pairs = trial % 4;
    for (int k = 0; k < pairs; ++k) {
      const C r = std::polar(0.3 + 0.65 * u(2 * k), M_PI * u(2 * k + 1));
      roots.push_back(r);
      roots.push_back(std::conj(r));
    }
    if (trial % 3 == 0) roots.push_back(0.9 * (2.0 * u(9) - 1.0));
    const double eps = std::pow(10.0, -6.0 + 3.0 * u(10));
    const bool outside = trial % 2 == 1;
    const double radius = outside ? 1.0 + eps : 1.0 - eps;
    if (trial % 5 < 2) {
      roots.push_back(trial % 5 == 0 ? radius : -radius);
    } else {
      const C r = std::polar(radius, M_PI * u(11));
      roots.push_back(r);
      roots.push_back(std::conj(r));
    }
    const Eigen::VectorXd a = monic_from_roots(roots);
    EXPECT_EQ(schur_cohn_stable(a), !outside) << "trial " << trial << ", critical radius " << radius;
    // The roots' own verdict agrees (guards the oracle's construction).
    EXPECT_EQ(max_root_modulus(a) < 1.0, !outside) << "trial " << trial;
    ++cases;
  }
  EXPECT_EQ(cases, 300);
}

// Above the search's orders (61 coefficients) the test works in a heap buffer instead of the
// stack: degrees 61 … 80, even and odd, with one real root or pair inside or outside.
TEST(SchurCohnTest, AgreesWithPrescribedRootsAboveTheSearchOrders) {
  using C = std::complex<double>;
  for (int degree = 61; degree <= 80; ++degree) {
    for (const bool outside : {false, true}) {
      std::vector<C> roots;
      const int pairs = (degree - 1) / 2;
      for (int k = 0; k < pairs; ++k) {
        const C r = std::polar(0.2 + 0.3 * k / pairs, M_PI * (k + 0.5) / pairs);
        roots.push_back(r);
        roots.push_back(std::conj(r));
      }
      const double critical = outside ? 1.2 : 0.8;
      if (degree % 2 == 1) {
        roots.push_back(-critical);
      } else {
        roots.push_back(std::polar(critical, 0.3));
        roots.push_back(std::polar(critical, -0.3));
      }
      ASSERT_EQ(static_cast<int>(roots.size()), degree);
      const Eigen::VectorXd a = monic_from_roots(roots);
      ASSERT_GT(a.size(), 61);
      EXPECT_EQ(schur_cohn_stable(a), !outside) << "degree " << degree;
      EXPECT_EQ(max_root_modulus(a) < 1.0, !outside) << "degree " << degree;  // the oracle's own verdict
    }
  }
}

TEST(SchurCohnTest, RootsExactlyOnTheCircleAreNotStable) {
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector2d(1.0, -1.0)));          // z = 1 (an integrator)
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector2d(1.0, 1.0)));           // z = −1
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector3d(1.0, 0.0, 1.0)));      // z = ± j
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector3d(1.0, -1.5, 0.5)));     // z = 1, 0.5
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector3d(1.0, -2.0, 1.0)));     // double root at 1
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector4d(1.0, -0.5, 1.0, -0.5)));  // (z − 0.5)(z² + 1)
  EXPECT_TRUE(schur_cohn_stable(Eigen::Vector3d(1.0, -1.5, 0.56)));     // z = 0.7, 0.8
  EXPECT_TRUE(schur_cohn_stable(Eigen::VectorXd::Ones(1)));              // no roots
  EXPECT_TRUE(schur_cohn_stable(Eigen::Vector3d(2.0, -3.0, 1.12)));     // 2 (z − 0.7)(z − 0.8): leading ≠ 1
  EXPECT_FALSE(schur_cohn_stable(Eigen::Vector3d(1.0, 0.0, kNaN)));
  EXPECT_TRUE(throws_invalid([] { schur_cohn_stable(Eigen::Vector2d(0.0, 1.0)); }, "a", "leading"));
  EXPECT_TRUE(throws_invalid([] { schur_cohn_stable(Eigen::VectorXd(0)); }, "a"));
}

// ---------------------------------------------------------------------------------------------
// (6) Bad input.

TEST(DeltaFTest, RejectsMismatchedMultichannelOrZeroSignalsNamingTheField) {
  const Reference r = trajectory(0.6, 30.0, 2000.0);
  const Signal& x = r.snap;
  const Signal t(1e-6 * x.samples(), kT);
  const DeltaFSearchSpec small{0, 2, 0, 2, 0, 2, UnstableCandidates::kExclude};
  const Eigen::Index N = x.length();
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(t, Signal(x.samples().topRows(N - 1), kT), DeltaFInput::kSnap, small); },
                             "input", "length"));
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(t, Signal(x.samples(), 1e-4), DeltaFInput::kSnap, small); }, "input",
                             "sample time"));
  Eigen::MatrixXd two(N, 2);
  two << t.samples(), t.samples();
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(Signal(two, kT), x, DeltaFInput::kSnap, small); }, "target", "one channel"));
  two << x.samples(), x.samples();
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(t, Signal(two, kT), DeltaFInput::kSnap, small); }, "input", "one channel"));
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(Signal::zeros(N, 1, kT), x, DeltaFInput::kSnap, small); }, "target",
                             "identically zero"));
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(t, Signal::zeros(N, 1, kT), DeltaFInput::kSnap, small); }, "input",
                             "identically zero"));
  // The oracle and the single fit check the same way.
  EXPECT_TRUE(throws_invalid([&] { search_deltaf_independent(Signal::zeros(N, 1, kT), x, DeltaFInput::kSnap, small); }, "target"));
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t, Signal(x.samples(), 1e-4), DeltaFInput::kSnap, 1, 1, 1); }, "input"));
  // Empty signals are rejected, not read out of bounds.
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(Signal::zeros(0, 1, kT), Signal::zeros(0, 1, kT), DeltaFInput::kSnap, small); },
                             "target"));
}

TEST(DeltaFTest, RejectsEmptyOrOversizedRangesNamingTheRange) {
  const Reference r = trajectory(0.6, 30.0, 2000.0);
  const Signal t(1e-6 * r.snap.samples(), kT);
  const Eigen::Index N = t.length();
  auto search = [&](DeltaFSearchSpec spec) { return [&, spec] { search_deltaf(t, r.snap, DeltaFInput::kSnap, spec); }; };
  EXPECT_TRUE(throws_invalid(search({3, 2, 0, 2, 0, 2}), "d", "empty range"));
  EXPECT_TRUE(throws_invalid(search({0, 2, 5, 4, 0, 2}), "m", "empty range"));
  EXPECT_TRUE(throws_invalid(search({0, 2, 0, 2, 1, 0}), "n", "empty range"));
  EXPECT_TRUE(throws_invalid(search({0, 2, -1, 2, 0, 2}), "m"));
  EXPECT_TRUE(throws_invalid(search({0, 2, 0, 2, -1, 2}), "n"));
  EXPECT_TRUE(throws_invalid(search({0, 2, 0, 61, 0, 2}), "m", "60"));
  EXPECT_TRUE(throws_invalid(search({0, 2, 0, 2, 0, 61}), "n", "60"));
  ASSERT_GT(r.snap.samples().middleRows(45, 41).cwiseAbs().maxCoeff(), 0.0);  // the move starts at sample 50
  const int quarter = static_cast<int>(N / 4);
  EXPECT_TRUE(throws_invalid(search({0, quarter + 1, 0, 2, 0, 2}), "d", "N/4"));
  EXPECT_TRUE(throws_invalid(search({-quarter - 1, 0, 0, 2, 0, 2}), "d", "N/4"));
  // Too many parameters for the data: 41 samples, n + m + 1 = 41.
  const Signal t41(t.samples().middleRows(45, 41), kT), x41(r.snap.samples().middleRows(45, 41), kT);
  EXPECT_TRUE(throws_invalid([&] { search_deltaf(t41, x41, DeltaFInput::kSnap, {0, 0, 0, 20, 0, 20}); }, "m", "parameters"));
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t41, x41, DeltaFInput::kSnap, 0, 20, 20); }, "m", "parameters"));
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t, r.snap, DeltaFInput::kSnap, 0, -1, 0); }, "m"));
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t, r.snap, DeltaFInput::kSnap, 0, 0, 61); }, "n"));
  EXPECT_NO_THROW(validate(DeltaFSearchSpec{}, N));
}

TEST(DeltaFTest, FitOfAnOverParameterizedStructureIsRejected) {
  // (0.5 − 0.3 z⁻¹)/(1 − 0.6 z⁻¹) = 0.5: its target t[k] = 0.5 x[k + 2] makes the lag t[k − 1]
  // equal to 0.5 x[k + 1], so every structure with n ≥ 1 and m ≥ 1 has a singular regressor.
  const Eigen::VectorXd x = padded_noise(5, 500, 300, 51);
  const Signal t(delta_f_loop(Eigen::Vector2d(0.5, -0.3), kTrueA, 2, x), 1e-3), in(x, 1e-3);
  EXPECT_LT((t.channel(0).head(x.size() - 2) - 0.5 * x.tail(x.size() - 2)).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t, in, DeltaFInput::kSnap, 2, 1, 1); }, "m", "rank deficient"));
  EXPECT_TRUE(throws_invalid([&] { fit_deltaf(t, in, DeltaFInput::kSnap, 2, 2, 2); }, "m", "rank deficient"));
  const DeltaFModel fir = fit_deltaf(t, in, DeltaFInput::kSnap, 2, 0, 0);
  EXPECT_NEAR(fir.b(0), 0.5, 1e-12);

  const DeltaFSearchSpec spec{2, 2, 0, 2, 0, 2, UnstableCandidates::kExclude};
  const DeltaFSearchResult r = search_deltaf(t, in, DeltaFInput::kSnap, spec);
  ASSERT_EQ(r.candidates.size(), 9u);
  for (const DeltaFCandidate& c : r.candidates) {
    EXPECT_EQ(c.rank_deficient, c.n >= 1 && c.m >= 1) << "m = " << c.m << ", n = " << c.n;
    if (c.rank_deficient) {
      EXPECT_FALSE(c.ranked());
      EXPECT_TRUE(std::isnan(c.equation_error_rms));
    }
  }
  EXPECT_EQ(r.rank_deficient_count, 4);
  ASSERT_TRUE(r.found);
  // Several structures are exact (FIRs with trailing zeros, n = 1 with a₁ = 0); their output
  // errors are rounding noise, which ties them, and the tie goes to the fewest parameters.
  EXPECT_EQ(r.best.m, 0);
  EXPECT_EQ(r.best.n, 0);
  EXPECT_NEAR(r.best_model.b(0), 0.5, 1e-12);
  // The oracle flags the same candidates.
  const DeltaFSearchResult slow = search_deltaf_independent(t, in, DeltaFInput::kSnap, spec);
  for (std::size_t i = 0; i < r.candidates.size(); ++i) EXPECT_EQ(r.candidates[i].rank_deficient, slow.candidates[i].rank_deficient);
}

// ---------------------------------------------------------------------------------------------
// (7) The model as it runs.

TEST(DeltaFTest, ApplyEqualsTheDifferenceEquationForEveryShift) {
  const Eigen::VectorXd x = seeded_normal(400, 1, 61);
  const Eigen::Vector3d b(0.4, -0.1, 0.25);
  const Eigen::Vector4d a(1.0, -0.9, 0.2, 0.05);
  for (int d : {-3, 0, 1, 7}) {
    const DeltaFModel m = make_model(d, b, a, 1e-3);
    const Eigen::VectorXd y = m.apply(Signal(x, 1e-3)).channel(0);
    EXPECT_LT((y - delta_f_loop(b, a, d, x)).cwiseAbs().maxCoeff(), 1e-12) << "d = " << d;
  }
  // FIR (n = 0) and a longer numerator than denominator.
  const Eigen::VectorXd fir = Eigen::Vector4d(1.0, 2.0, -1.0, 0.5);
  const DeltaFModel m = make_model(2, fir, Eigen::VectorXd::Ones(1), 1e-3);
  EXPECT_LT((m.apply(Signal(x, 1e-3)).channel(0) - delta_f_loop(fir, Eigen::VectorXd::Ones(1), 2, x)).cwiseAbs().maxCoeff(), 1e-12);
  // Per channel.
  Eigen::MatrixXd X(400, 2);
  X << x, -2.0 * x;
  const Signal Y = make_model(1, b, a, 1e-3).apply(Signal(X, 1e-3));
  ASSERT_EQ(Y.channels(), 2);
  EXPECT_LT((Y.channel(1) + 2.0 * delta_f_loop(b, a, 1, x)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(throws_invalid([&] { make_model(1, b, a, 1e-3).apply(Signal(x, 2e-3)); }, "signal", "sample time"));
}

TEST(DeltaFTest, FrequencyResponseIsTheSteadyStateResponseToASinusoid) {
  // Independent of the formula: run the filter on cos(ωkT) and read amplitude and phase off the
  // steady state, y[k] = |H| cos(ωkT + ∠H) (the transient dies as 0.9^k).
  const double T = 1e-3;
  const Eigen::Vector3d b(0.4, -0.1, 0.25);
  const Eigen::Vector3d a(1.0, -0.9, 0.2);
  const DeltaFModel m = make_model(3, b, a, T);
  const Eigen::Vector4d f(5.0, 37.0, 120.0, 410.0);
  const Eigen::VectorXcd H = m.frequency_response(f);
  const Eigen::Index N = 4000;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    Eigen::VectorXd x(N);
    for (Eigen::Index k = 0; k < N; ++k) x(k) = std::cos(2.0 * M_PI * f(i) * T * static_cast<double>(k));
    const Eigen::VectorXd y = m.apply(Signal(x, T)).channel(0);
    for (Eigen::Index k = 1000; k < 1100; ++k) {
      const double expected = std::abs(H(i)) * std::cos(2.0 * M_PI * f(i) * T * static_cast<double>(k) + std::arg(H(i)));
      EXPECT_NEAR(y(k), expected, 1e-9) << f(i) << " Hz, k = " << k;
    }
    EXPECT_LT(std::abs(H(i) - delta_f_closed_form(b, a, 3, f(i), T)), 1e-12 * std::abs(H(i)));
  }
  // Static gain B(1)/A(1), and the shift is a pure phase e^{jωTd}.
  EXPECT_NEAR(m.frequency_response(Eigen::VectorXd::Zero(1))(0).real(), b.sum() / a.sum(), 1e-12);
  const DeltaFModel m0 = make_model(0, b, a, T);
  const Eigen::VectorXcd H0 = m0.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(std::abs(H(i)), std::abs(H0(i)), 1e-12);
    EXPECT_LT(std::abs(H(i) - H0(i) * std::polar(1.0, 2.0 * M_PI * f(i) * T * 3.0)), 1e-12);
  }
}

}  // namespace
}  // namespace fftune
