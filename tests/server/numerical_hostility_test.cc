// Numerical hostility through the API (issue 9): models with poles on the unit circle, a
// closed loop that is only marginally stable, a near-cancelling pole-zero pair, zeros on the
// unit circle and outside it, an unstable plant; references without acceleration (singular
// regressors); trials of all zeros, of 1e-300 and of 1e200. Every request is answered 2xx or 4xx,
// every job ends (succeeded, or failed with a reason that names the cause), and no stored record
// holds a non-finite number — which the JSON would show as null where a number belongs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// The paths of the nulls and non-finite numbers in j.
void non_numbers(const Json& j, const std::string& path, std::vector<std::string>& out) {
  if (j.is_null()) out.push_back(path);
  else if (j.is_number_float() && !std::isfinite(j.get<double>())) out.push_back(path + " (non-finite)");
  else if (j.is_object()) {
    // A ΔF candidate that is not ranked has no output error, as its schema says: unstable (by the
    // search's pole margin) and excluded.
    const bool unranked = j.contains("fit_error") && j["fit_error"].is_null() && j.value("stable", true) == false && j.value("stabilized", true) == false;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (unranked && it.key() == "fit_error") continue;
      non_numbers(it.value(), path + "." + it.key(), out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) non_numbers(j[i], path + "[" + std::to_string(i) + "]", out);
  }
}

::testing::AssertionResult all_numbers(const Json& j, const std::string& what) {
  std::vector<std::string> bad;
  non_numbers(j, what, bad);
  if (bad.empty()) return ::testing::AssertionSuccess();
  auto failure = ::testing::AssertionFailure() << what << " holds null/non-finite values at:";
  for (std::size_t i = 0; i < bad.size() && i < 8; ++i) failure << " " << bad[i];
  return failure;
}

class NumericalHostility : public ::testing::Test {
 protected:
  Daemon d;
  /// Runs a job to its end; a failed job must say why.
  Json run_job(const std::string& kind, const Json& params, const std::string& label) {
    const auto r = d.post_json("/api/v1/jobs", {{"kind", kind}, {"params", params}});
    EXPECT_TRUE(r && (r->status == 202 || (r->status >= 400 && r->status < 500))) << label << ": " << (r ? r->body : "no answer");
    if (!r || r->status != 202) return Json();
    const Json job = body_json(d.get("/api/v1/jobs/" + std::to_string(body_json(r)["id"].get<int>()) + "?wait=60"));
    EXPECT_TRUE(job["status"] == "succeeded" || job["status"] == "failed") << label << ": " << job.dump().substr(0, 300);
    if (job["status"] == "succeeded") {
      EXPECT_TRUE(all_numbers(job["result"], label + " result"));
    } else {
      EXPECT_FALSE(job["error"].get<std::string>().empty()) << label;
    }
    return job;
  }
};

TEST_F(NumericalHostility, HostileModelsGiveReportedResultsOr4xxNeverNonFiniteRecords) {
  const int ref = body_json(d.post_json("/api/v1/references", {{"name", "t"}, {"sample_time", 1e-3}, {"kind", "fourth_order"}, {"distance", 0.01},
                                                                {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}}))["id"];
  const int flat = body_json(d.post_json("/api/v1/references",
                                         {{"name", "flat"}, {"sample_time", 1e-3}, {"kind", "samples"}, {"position", std::vector<double>(500, 0.0)}}))["id"];
  auto tf = [](std::vector<double> num, std::vector<double> den) { return Json{{"type", "tf"}, {"num", num}, {"den", den}}; };
  auto zpk = [](Json zeros, Json poles, double gain) { return Json{{"type", "zpk"}, {"zeros", zeros}, {"poles", poles}, {"gain", gain}}; };
  struct Case {
    std::string name;
    Json plant, feedback;
    bool closed_loop_stable;
  };
  const std::vector<Case> cases{
      {"integrator, no feedback (closed-loop pole at z = 1)", tf({0, 1}, {1, -1}), tf({0}, {1}), false},
      {"integrator, gain 2 (closed-loop pole at z = −1)", tf({0, 1}, {1, -1}), tf({2}, {1}), false},
      {"double integrator under PD", tf({0, 1e-6, 1e-6}, {1, -2, 1}), tf({40000, -38000}, {1, 0}), true},
      {"pole-zero pair 1e-7 apart", zpk({{0.9, 0}}, {{0.9000001, 0}, {0.5, 0}}, 0.05), tf({1}, {1}), true},
      {"zero on the unit circle (z = −1)", zpk({{-1, 0}}, {{0.5, 0}, {0.6, 0}}, 0.05), tf({1}, {1}), true},
      {"non-minimum-phase zero (z = 1.5)", zpk({{1.5, 0}}, {{0.5, 0}, {0.6, 0}}, 0.05), tf({1}, {1}), true},
      {"unstable plant (z = 1.2) under feedback", zpk(Json::array(), {{1.2, 0}}, 1.0), tf({0.5}, {1}), true},
  };
  int reported_failures = 0;
  std::vector<std::string> axes;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto created = d.post_json("/api/v1/axes", {{"name", c.name}, {"sample_time", 1e-3}, {"plant", c.plant}, {"feedback", c.feedback}});
    ASSERT_TRUE(created && created->status == 201) << (created ? created->body : "no answer");
    const Json axis = body_json(created);
    EXPECT_EQ(axis["loop"]["closed_loop_stable"], c.closed_loop_stable) << "the loop analysis reports the stability";
    const std::string a = "/api/v1/axes/" + std::to_string(axis["id"].get<int>());
    axes.push_back(a);
    const auto sim = d.post_json(a + "/simulate", {{"reference_id", ref}});
    ASSERT_TRUE(sim && sim->status == 201) << (sim ? sim->body : "no answer");
    EXPECT_TRUE(all_numbers(body_json(sim)["metrics"], "simulated trial metrics"));
    for (const char* algorithm : {"model_inversion", "tc_inversion", "noilc"}) {
      const auto s = d.post_json(a + "/ilc-sessions", {{"reference_id", ref}, {"algorithm", algorithm}});
      ASSERT_TRUE(s);
      if (s->status != 201) {  // nothing to invert: a 4xx that says so
        EXPECT_TRUE(is_problem(s, s->status)) << algorithm << ": " << s->body;
        EXPECT_GE(s->status, 400);
        EXPECT_LT(s->status, 500);
        ++reported_failures;
        continue;
      }
      const int session = body_json(s)["id"];
      const auto run = d.post_json("/api/v1/ilc-sessions/" + std::to_string(session) + "/run", {{"iterations", 3}});
      ASSERT_TRUE(run && run->status == 202) << algorithm << ": " << (run ? run->body : "no answer");
      const Json job = body_json(d.get("/api/v1/jobs/" + std::to_string(body_json(run)["job_id"].get<int>()) + "?wait=60"));
      EXPECT_TRUE(job["status"] == "succeeded" || (job["status"] == "failed" && !job["error"].get<std::string>().empty())) << job.dump().substr(0, 300);
      const Json stored = body_json(d.get("/api/v1/ilc-sessions/" + std::to_string(session)));
      EXPECT_TRUE(all_numbers(stored["history"], std::string(algorithm) + " history"));
      if (stored["status"] == "diverged") {
        EXPECT_FALSE(stored["status_reason"].get<std::string>().empty());
      }
    }
    const Json pipeline = run_job("pipeline", {{"axis_id", axis["id"]}, {"reference_id", ref}, {"ilc_iterations", 2}, {"d", {0, 1}}, {"m", {0, 1}}, {"n", {0, 1}}},
                                  c.name + " pipeline");
    if (pipeline.is_object() && pipeline["status"] == "failed") ++reported_failures;
    // No acceleration in the reference: the acceleration/jerk/snap regressors are all zero.
    const Json fit = run_job("ff_fit", {{"axis_id", axis["id"]}, {"reference_id", flat}, {"target", std::vector<double>(500, 1e-3)}}, c.name + " ff_fit");
    ASSERT_TRUE(fit.is_object());
    EXPECT_EQ(fit["status"], "failed");
    EXPECT_NE(fit["error"].get<std::string>().find("identically zero"), std::string::npos) << fit["error"];
  }
  // Something in the corpus is beyond inverting, and says so (not every case succeeds silently).
  EXPECT_GT(reported_failures, 0);
  // Every stored trial's metrics are numbers.
  int checked = 0;
  for (const std::string& a : axes) {
    const Json list = body_json(d.get(a + "/trials?limit=1000"));
    for (const Json& t : list["items"]) {
      EXPECT_TRUE(all_numbers(t["metrics"], "trial " + std::to_string(t["id"].get<int>()) + " metrics"));
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST_F(NumericalHostility, TrialsAtTheEndsOfTheDoubleRangeGetTheirTrueMetricsOrA400) {
  const int axis = body_json(d.post_json("/api/v1/axes", {{"name", "x"}, {"preset", "dai-double-mass"}}))["id"];
  const std::string trials = "/api/v1/axes/" + std::to_string(axis) + "/trials";
  // All zeros, 1e-300 (e² underflows), 1e200 (e² overflows): rms = |a|, two_norm = |a|·sqrt(N).
  for (const double a : {0.0, 1e-300, 1e200}) {
    const auto r = d.post_json(trials, {{"signals", {{"e", std::vector<double>(400, a)}, {"y", std::vector<double>(400, 0.0)}}}});
    ASSERT_TRUE(r && r->status == 201) << a << ": " << (r ? r->body : "no answer");
    const Json m = body_json(r)["metrics"];
    ASSERT_TRUE(all_numbers(m, "metrics")) << a;
    EXPECT_NEAR(m["rms"].get<double>(), a, 1e-14 * a) << a;
    EXPECT_EQ(m["max"].get<double>(), a) << a;
    EXPECT_NEAR(m["two_norm"].get<double>(), 20.0 * a, 20e-14 * a) << a;
    // Its error plot is drawn (it once answered 400 at 1e200: e² of the moving MSD overflowed).
    const auto plot = d.get("/api/v1/trials/" + std::to_string(body_json(r)["id"].get<int>()) + "/plots/error.png");
    ASSERT_TRUE(plot);
    EXPECT_EQ(plot->status, 200) << a << ": " << plot->body.substr(0, 300);
    EXPECT_EQ(plot->get_header_value("Content-Type"), "image/png") << a;
  }
  {
    std::vector<double> swinging(400);
    for (std::size_t k = 0; k < swinging.size(); ++k) swinging[k] = 1e200 * std::sin(0.1 * static_cast<double>(k));
    const auto r = d.post_json(trials, {{"signals", {{"e", swinging}, {"y", std::vector<double>(400, 0.0)}}}});
    ASSERT_EQ(r->status, 201) << r->body;
    EXPECT_EQ(d.get("/api/v1/trials/" + std::to_string(body_json(r)["id"].get<int>()) + "/plots/error.png")->status, 200);
  }
  // y + e beyond the largest double: r would be inf — refused, naming r; nothing stored.
  const double big = 0.9 * std::numeric_limits<double>::max();
  const std::size_t before = body_json(d.get(trials))["total"];
  const auto overflow = d.post_json(trials, {{"signals", {{"e", std::vector<double>(10, big)}, {"y", std::vector<double>(10, big)}}}});
  EXPECT_TRUE(is_problem(overflow, 400, "signals.r")) << overflow->body;
  // An error whose two-norm exceeds the largest double: refused, naming e.
  const auto norm = d.post_json(trials, {{"signals", {{"e", std::vector<double>(10, big)}, {"y", std::vector<double>(10, 0.0)}}}});
  EXPECT_TRUE(is_problem(norm, 400, "signals.e")) << norm->body;
  EXPECT_EQ(body_json(d.get(trials))["total"], before);
}

}  // namespace
}  // namespace fftune::testing
