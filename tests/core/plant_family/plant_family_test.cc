// Issue 18 item 2: the generated plant family (plant_family.h) in CI — 100 kept loops, every
// check of issue 18 on each (bench/plant_family_bench.cc runs 1000).
#include "tests/core/plant_family/plant_family.h"

#include <gtest/gtest.h>

#include <map>
#include <numbers>
#include <set>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"

namespace fftune::testing {
namespace {

const std::vector<GeneratedLoop>& hundred_loops() {
  static const std::vector<GeneratedLoop> loops = kept_loops(1, 100);
  return loops;
}

// Every loop: each ILC algorithm cuts the RMS error ≥ 10× within 5 iterations (or refuses for
// a structural reason — counted as a failure here: none is expected), the pipeline recommends
// nothing worse than the basis alone, the fitted acceleration (static-gain plants: position)
// coefficient is within 3 % of the truth the loop was built from, IV tuning improves. The
// truths are independent of fftune's model: the physical parameters drawn, and the error the
// virtual stage measures.
TEST(PlantFamily, EveryCheckPassesOnAHundredGeneratedLoops) {
  const CheckSpec spec;
  std::map<std::string, int> passed;
  for (const GeneratedLoop& loop : hundred_loops()) {
    const LoopOutcome outcome = check_loop(loop, spec);
    for (const CheckOutcome& c : outcome.checks) {
      if (c.ok) ++passed[c.name];
      else ADD_FAILURE() << loop.description << "\n  " << c.name << ": " << c.reason;
    }
  }
  for (const auto& [name, count] : passed) RecordProperty(name, count);
  EXPECT_EQ(passed["tc_inversion"], 100);
}

// Deterministic: a seed gives the same loop, matrix for matrix; and the hundred cover what the
// issue lists — every plant kind, delays of every kind, every discretization, masses over six
// decades and sample times 50 µs … 2 ms.
TEST(PlantFamily, IsDeterministicAndCoversTheFamily) {
  const GeneratedLoop a = build_loop(draw_loop(93)), b = build_loop(draw_loop(93));
  EXPECT_EQ(a.plant.A(), b.plant.A());
  EXPECT_EQ(a.feedback.C(), b.feedback.C());
  EXPECT_EQ(a.description, b.description);
  std::set<PlantKind> kinds;
  std::set<ControllerMethod> methods;
  std::set<DelayKind> delays;
  double lightest = 1e300, heaviest = 0, fastest = 1e300, slowest = 0;
  for (const GeneratedLoop& l : hundred_loops()) {
    kinds.insert(l.spec.plant);
    methods.insert(l.spec.method);
    delays.insert(l.spec.delay);
    if (std::isfinite(l.spec.mass_kg)) {
      lightest = std::min(lightest, l.spec.mass_kg);
      heaviest = std::max(heaviest, l.spec.mass_kg);
    }
    fastest = std::min(fastest, l.spec.sample_time_s);
    slowest = std::max(slowest, l.spec.sample_time_s);
  }
  EXPECT_EQ(kinds.size(), 5u);
  EXPECT_EQ(methods.size(), 3u);
  EXPECT_EQ(delays.size(), 3u);
  EXPECT_LT(lightest, 1e-2);
  EXPECT_GT(heaviest, 1e2);
  EXPECT_LT(fastest, 1e-4);
  EXPECT_GT(slowest, 1e-3);
}

// The keep decision against independent evaluations: the closed loop's poles as roots of the
// characteristic polynomial den_P den_K + num_P num_K (polynomial arithmetic, not an eigen
// solve of the interconnection), and at every gain crossover fftune reported, |L| = 1 and the
// phase margin recomputed from L evaluated by a dense LU of (zI − A).
TEST(PlantFamily, KeptLoopsAreStableWithTheMarginsTheyClaim) {
  for (const GeneratedLoop& l : hundred_loops()) {
    SCOPED_TRACE(l.description);
    const TransferFunction P = to_transfer_function(l.plant), K = to_transfer_function(l.feedback);
    const Eigen::VectorXd characteristic = poly_add(poly_multiply(P.den(), K.den()), poly_multiply(P.num(), K.num()));
    EXPECT_LT(poly_roots(characteristic).cwiseAbs().maxCoeff(), 1.0 + 1e-6);
    const StateSpace L = series(l.feedback, l.plant);
    const LoopAnalysis analysis = analyze_loop(l.plant, l.feedback, std::min(0.1, l.spec.crossover_hz / 1000.0), 0.0, 4000);
    double smallest_pm = 1e300;
    for (const GainCrossover& g : analysis.channels.front().gain_crossovers) {
      const std::complex<double> value = L.evaluate(L.time_base().frequency_point(g.frequency_hz))(0, 0);
      EXPECT_NEAR(std::abs(value), 1.0, 1e-6);
      double pm = 180.0 + std::arg(value) * 180.0 / std::numbers::pi;
      if (pm > 180.0) pm -= 360.0;
      smallest_pm = std::min(smallest_pm, pm);
    }
    EXPECT_GE(smallest_pm, 25.0);
    EXPECT_NEAR(smallest_pm, l.phase_margin_deg, 1e-6);
  }
}

}  // namespace
}  // namespace fftune::testing
