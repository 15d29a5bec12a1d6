// Hostile input against a real fftuned (issue 9's corpus, first part): every field of the main
// creating requests replaced by each of a list of bad values (wrong types, NaN/Inf, 1e308, huge
// integers, SQL and HTML injection, path traversal, empty containers), each field removed, first
// array entries spoiled, plus malformed bodies (truncated, deeply nested, invalid UTF-8) and
// hostile paths. Each answer is 2xx (the value was acceptable) or 4xx — never 5xx, never a
// hang — the daemon stays healthy, and the records stored are exactly those answered 2xx.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "tests/server/daemon_fixture.h"
#include "tests/server/test_postgres.h"

namespace fftune::testing {
namespace {

std::vector<Json> bad_values() {
  return {nullptr, "", "x", "<script>alert(1)</script>", "'; DROP TABLE axes; --", -1, 0, 1e308, -1e308,
          Json::array(), Json::object(), Json::array({1, 2}), Json{{"a", 1}}, true, "1e400", "../../etc/passwd",
          std::numeric_limits<std::int64_t>::max(), -0.0};
}

/// Every field replaced by each bad value, every field removed, recursively; first array entries
/// replaced by the first bad values.
void mutations(const Json& obj, std::vector<Json>& out) {
  if (obj.is_object()) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      for (const Json& v : bad_values()) {
        Json o = obj;
        o[it.key()] = v;
        out.push_back(o);
      }
      std::vector<Json> inner;
      mutations(it.value(), inner);
      for (const Json& v : inner) {
        Json o = obj;
        o[it.key()] = v;
        out.push_back(o);
      }
      Json o = obj;
      o.erase(it.key());
      out.push_back(o);
    }
  } else if (obj.is_array() && !obj.empty()) {
    const auto bad = bad_values();
    for (std::size_t i = 0; i < 8; ++i) {
      Json o = obj;
      o[0] = bad[i];
      out.push_back(o);
    }
  }
}

struct Counts {
  std::int64_t axes, references, trials, jobs, ilc_sessions, tuning_sessions;
  bool operator==(const Counts&) const = default;
};

/// GetParam(): the backend, "sqlite" or "postgresql" (a fresh schema on the test server).
class HostileInput : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    std::string storage_args;
    if (GetParam() == "postgresql") {
      if (test_postgres_server().empty()) GTEST_SKIP() << "FFTUNE_TEST_POSTGRES is not set (./fftune.sh pg-start prints one)";
      schema_ = std::make_unique<PostgresSchema>("hostile");
      storage_args = schema_->storage_args();
    }
    daemon_ = std::make_unique<Daemon>(storage_args);
    ASSERT_TRUE(daemon_->running());
  }
  void TearDown() override {
    daemon_.reset();
    schema_.reset();
  }
  std::int64_t total(const std::string& path) { return body_json(daemon_->get(path))["total"].get<std::int64_t>(); }
  Counts counts(int axis) {
    return {total("/api/v1/axes"), total("/api/v1/references"), total("/api/v1/axes/" + std::to_string(axis) + "/trials"), total("/api/v1/jobs"),
            total("/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions"), total("/api/v1/axes/" + std::to_string(axis) + "/tuning-sessions")};
  }
  std::unique_ptr<PostgresSchema> schema_;
  std::unique_ptr<Daemon> daemon_;
};

TEST_P(HostileInput, EveryRequestIsAnsweredWithoutA5xxAndOnlyAcceptedOnesAreStored) {
  const Daemon& d = *daemon_;
  const int axis = body_json(d.post_json("/api/v1/axes", {{"name", "x"}, {"preset", "dai-double-mass"}}))["id"];
  const int ref = body_json(d.post_json("/api/v1/references", {{"name", "t"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                                                                {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}}))["id"];
  const std::string a = "/api/v1/axes/" + std::to_string(axis);
  struct Template {
    std::string path;
    Json body;
    std::int64_t Counts::*creates;  // the record a 2xx answer stores
  };
  const std::vector<Template> templates{
      {"/api/v1/axes", {{"name", "y"}, {"preset", "feng-piezo"}}, &Counts::axes},
      {"/api/v1/axes", {{"name", "z"}, {"sample_time", 1e-3}, {"plant", {{"num", {1}}, {"den", {1, -0.5}}}}, {"feedback", {{"num", {1}}, {"den", {1}}}}}, &Counts::axes},
      {"/api/v1/references", {{"name", "r"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", 1e-6}}, &Counts::references},
      {"/api/v1/references", {{"name", "s"}, {"sample_time", 1e-3}, {"kind", "samples"}, {"position", {0, 1, 2}}}, &Counts::references},
      {a + "/trials", {{"reference_id", ref}, {"signals", {{"e", {0.1, 0.2}}}}}, &Counts::trials},
      {a + "/simulate", {{"reference_id", ref}}, &Counts::trials},
      {"/api/v1/jobs", {{"kind", "compare"}, {"params", {{"axis_id", axis}, {"methods", {"zpetc"}}, {"schedule", {{{"reference_id", ref}, {"iterations", 1}}}}}}}, &Counts::jobs},
      {"/api/v1/jobs", {{"kind", "deltaf_search"}, {"params", {{"axis_id", axis}, {"reference_id", ref}, {"target", {0.1, 0.2, 0.3}}, {"d", {0, 2}}}}}, &Counts::jobs},
      {a + "/ilc-sessions", {{"reference_id", ref}}, &Counts::ilc_sessions},
      {a + "/tuning-sessions", {{"method", "iv"}, {"stage", "sim"}}, &Counts::tuning_sessions},
  };
  std::map<int, int> statuses;
  int requests = 0;
  Counts expected = counts(axis);
  for (const Template& t : templates) {
    std::vector<Json> bodies{t.body};
    mutations(t.body, bodies);
    for (const Json& body : bodies) {
      const auto r = d.post_json(t.path, body);
      ++requests;
      ASSERT_TRUE(r) << t.path << " " << body.dump() << ": no answer";
      ++statuses[r->status];
      ASSERT_LT(r->status, 500) << t.path << " " << body.dump() << ": " << r->body;
      if (r->status < 300) ++(expected.*t.creates);
      else EXPECT_TRUE(is_problem(r, r->status)) << t.path << " " << body.dump();
    }
  }
  // Malformed bodies and hostile paths.
  const std::string nested(10000, '['), closed(10000, ']');
  const std::vector<std::string> raws{"{", "[", "{\"a\":", nested + closed, "\xff\xfe", "null", "1", "{\"name\": \"\\ud800\"}",
                                      std::string(100, '{') + std::string(100, '}'), "{\"name\": NaN}", "{\"sample_time\": 1e400}"};
  for (const std::string& raw : raws)
    for (const std::string& path : std::vector<std::string>{"/api/v1/axes", "/api/v1/references", "/api/v1/jobs", a + "/trials"}) {
      const auto r = d.post(path, raw, "application/json");
      ++requests;
      ASSERT_TRUE(r) << path;
      ++statuses[r->status];
      EXPECT_GE(r->status, 400) << path << " " << raw.substr(0, 40);
      EXPECT_LT(r->status, 500) << path << " " << raw.substr(0, 40) << ": " << r->body;
    }
  for (const std::string path : {"/api/v1/axes/../../etc/passwd", "/api/v1/axes/%2e%2e%2f", "/api/v1/trials/99999999999999999999", "/api/v1/axes/-1",
                                 "/api/v1/jobs/0", "/api/v1/axes/1/plots/..%2f..%2fetc%2fpasswd", "/reports/axes/1e400",
                                 "/api/v1/compare?controllers=1&references=1&window=1e400", "/reports?axis=%00", "/api/v1/trials?limit=-5"}) {
    const auto r = d.get(path);
    ++requests;
    ASSERT_TRUE(r) << path;
    ++statuses[r->status];
    EXPECT_LT(r->status, 500) << path << ": " << r->body;
  }
  EXPECT_GT(requests, 700);
  EXPECT_EQ(d.get("/api/v1/health")->status, 200);
  // Exactly the accepted requests stored something (jobs may still be running: they are counted
  // when submitted).
  EXPECT_TRUE(counts(axis) == expected);
  std::string summary;
  for (const auto& [s, n] : statuses) summary += std::to_string(s) + ": " + std::to_string(n) + "  ";
  RecordProperty("statuses", summary);
  std::printf("%d hostile requests; statuses %s\n", requests, summary.c_str());
}

INSTANTIATE_TEST_SUITE_P(Backends, HostileInput, ::testing::Values("sqlite", "postgresql"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace fftune::testing
