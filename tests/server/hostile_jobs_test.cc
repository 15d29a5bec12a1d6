// Jobs and bodies a hostile or careless client sends (issue 19): a job too large for the
// daemon's budget is refused before it is queued, naming the parameter and the limit; a long
// job stops within about a second of its cancel; numeric parameters have ranges checked before
// anything is generated; unknown fields are refused, not stored. Against a real fftuned.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// n samples of a deterministic, broadband signal (no two equal), as a JSON array.
Json pseudo_random(std::size_t n, std::uint64_t seed) {
  Json a = Json::array();
  std::uint64_t x = seed;
  for (std::size_t i = 0; i < n; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    a.push_back(static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5);
  }
  return a;
}

class HostileJobs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--workers 1");
    axis_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    ref_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "move"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                                                                {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.05}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static std::int64_t jobs() { return body_json(daemon_->get("/api/v1/jobs?limit=1"))["total"]; }
  const Daemon& d() const { return *daemon_; }
  static Daemon* daemon_;
  static int axis_, ref_;
};

Daemon* HostileJobs::daemon_ = nullptr;
int HostileJobs::axis_ = 0;
int HostileJobs::ref_ = 0;

TEST_F(HostileJobs, ADeltaFSearchTooLargeForTheBudgetIsRefusedBeforeItIsQueued) {
  // d = [0, 24999] at N = 10⁵ once allocated a 20 GB matrix and the kernel killed the daemon.
  const std::int64_t before = jobs();
  const Json body = {{"kind", "deltaf_search"},
                     {"params", {{"target", pseudo_random(100000, 1)}, {"input", pseudo_random(100000, 2)}, {"sample_time", 2e-4}, {"d", {0, 24999}}}}};
  const auto start = Clock::now();
  const auto r = d().post_json("/api/v1/jobs", body);
  EXPECT_LT(seconds_since(start), 5.0);
  ASSERT_TRUE(is_problem(r, 422, "params.d"));
  const std::string detail = body_json(r)["detail"];
  EXPECT_NE(detail.find("MiB of memory"), std::string::npos) << detail;
  EXPECT_NE(detail.find("--job-memory-mb"), std::string::npos) << detail;
  EXPECT_EQ(jobs(), before);
  EXPECT_EQ(d().get("/api/v1/health")->status, 200);
}

TEST_F(HostileJobs, AJobThatWouldRunForHoursIsRefusedNamingItsParameter) {
  const auto r = d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"},
                                                {"params", {{"axis_id", axis_}, {"reference_id", ref_}, {"start_hz", 1.0}, {"step_hz", 1e-4}}}});
  ASSERT_TRUE(is_problem(r, 422, "params.step_hz"));
  EXPECT_NE(body_json(r)["detail"].get<std::string>().find("--job-time-limit-s"), std::string::npos) << r->body;
}

TEST_F(HostileJobs, AnAcceptedJobAnswersItsEstimate) {
  const auto r = d().post_json("/api/v1/jobs", {{"kind", "pipeline"}, {"params", {{"axis_id", axis_}, {"reference_id", ref_}, {"ilc_iterations", 2}}}});
  ASSERT_EQ(r->status, 202) << r->body;
  const Json job = body_json(r);
  EXPECT_GT(job["estimate"]["bytes"].get<double>(), 1e5);
  EXPECT_GT(job["estimate"]["seconds"].get<double>(), 0.0);
  EXPECT_FALSE(job["estimate"]["basis"].get<std::string>().empty());
  EXPECT_EQ(body_json(d().get("/api/v1/jobs/" + std::to_string(job["id"].get<int>()) + "?wait=60"))["status"], "succeeded");
}

TEST_F(HostileJobs, ACancelStopsALongSearchWithinAboutASecond) {
  // About a minute of search (10⁵ samples, 121 shifts × 21 × 21 orders), within the budget.
  const auto r = d().post_json("/api/v1/jobs", {{"kind", "deltaf_search"},
                                                {"params", {{"target", pseudo_random(100000, 3)}, {"input", pseudo_random(100000, 4)}, {"sample_time", 2e-4},
                                                            {"d", {0, 120}}}}});
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string path = "/api/v1/jobs/" + std::to_string(body_json(r)["id"].get<int>());
  for (int i = 0; i < 200 && body_json(d().get(path))["status"] != "running"; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // well into the search
  ASSERT_EQ(body_json(d().get(path))["status"], "running");
  const auto cancelled_at = Clock::now();
  ASSERT_EQ(d().post_json(path + "/cancel", Json::object())->status, 200);
  const Json done = body_json(d().get(path + "?wait=30"));
  const double took = seconds_since(cancelled_at);
  EXPECT_EQ(done["status"], "cancelled") << done.dump().substr(0, 300);
  std::cout << "[ measured ] the cancel took effect after " << took << " s\n";
  EXPECT_LT(took, 2.5) << "the cancel took effect after " << took << " s";
}

TEST_F(HostileJobs, SampleTimesAndDurationsHaveRangesCheckedBeforeAnythingIsGenerated) {
  const Json move = {{"name", "m"}, {"kind", "fourth_order"}, {"distance", 0.01}, {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}};
  const auto start = Clock::now();
  for (const double T : {1e150, 1e300, 1e308, 11.0, 1e-8, -2e-4, 0.0}) {
    Json body = move;
    body["sample_time"] = T;
    EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", body), 400, "sample_time")) << T;
  }
  Json long_dwell = move;
  long_dwell["sample_time"] = 2e-4;
  long_dwell["dwell"] = 1e300;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", long_dwell), 400));
  Json slow_jerk = move;  // the move itself lasts for years: bounded from the plan, not |d|/v
  slow_jerk["sample_time"] = 2e-4;
  slow_jerk["jerk"] = 1e-9;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", slow_jerk), 400, "distance"));
  EXPECT_LT(seconds_since(start), 5.0);
  Json axis = {{"name", "a"}, {"sample_time", 1e150}, {"plant", {{"type", "tf"}, {"num", {1}}, {"den", {1, -1}}}}, {"feedback", {{"type", "tf"}, {"num", {0.1}}, {"den", {1}}}}};
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", axis), 400, "sample_time"));
}

TEST_F(HostileJobs, UnknownFieldsAreRefusedAndNothingIsStored) {
  const std::int64_t before = jobs();
  // A misspelt "term" once ran the default fit (−328 kg) and reported success.
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "pipeline"}, {"params", {{"axis_id", axis_}, {"reference_id", ref_}, {"term", {"snap"}}}}}), 400,
                         "params.term"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "pipeline"}, {"params", {{"axis_id", axis_}, {"reference_id", ref_}, {"evaluate_reference_id", {ref_}}}}}),
                         400, "params.evaluate_reference_id"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "pipeline"}, {"params", {{"axis_id", axis_}, {"reference_id", ref_}}}, {"priority", 1}}), 400, "priority"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "compare"}, {"params", {{"axis_id", axis_}, {"methods", {"zpetc"}},
                                                                                         {"schedule", {{{"reference_id", ref_}, {"iteration", 2}}}}}}}),
                         400, "params.schedule[0].iteration"));
  // Fields fftuned sets itself are refused from a client.
  const auto session = d().post_json("/api/v1/axes/" + std::to_string(axis_) + "/ilc-sessions", {{"reference_id", ref_}, {"stage", "sim"}});
  ASSERT_EQ(session->status, 201) << session->body;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "ilc_run"}, {"params", {{"session_id", body_json(session)["id"]}, {"iterations", 1}, {"until_iteration", 99}}}}),
                         400, "params.until_iteration"));
  // 150 MB of unknown params were stored verbatim.
  Json padded = {{"axis_id", axis_}, {"reference_id", ref_}, {"notes", std::string(1 << 20, 'x')}};
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "ff_fit"}, {"params", padded}}), 400, "params.notes"));
  EXPECT_EQ(jobs(), before);
  // References and trials alike.
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", {{"name", "m"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01}, {"velocity", 0.2},
                                                             {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwel", 0.05}}),
                         400, "dwel"));
  const Json e = pseudo_random(body_json(d().get("/api/v1/references/" + std::to_string(ref_)))["length"].get<std::size_t>(), 5);
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes/" + std::to_string(axis_) + "/trials",
                                       {{"reference_id", ref_}, {"signals", {{"e", e}}}, {"applied", {{"notes", std::string(20000, 'x')}}}}),
                         400, "applied"));
  std::string deep = "1";
  for (int i = 0; i < 40; ++i) deep = "[" + deep + "]";
  EXPECT_TRUE(is_problem(d().post("/api/v1/axes/" + std::to_string(axis_) + "/trials",
                                  Json{{"reference_id", ref_}, {"signals", {{"e", e}}}}.dump().insert(1, "\"applied\": {\"a\": " + deep + "}, "),
                                  "application/json"),
                         400, "applied"));
}

}  // namespace
}  // namespace fftune::testing
