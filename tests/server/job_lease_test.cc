// Several fftuned processes on one database share the job queue: every job runs once, a job whose
// daemon is killed mid-run is retried by another one when its lease expires, and a clean shutdown
// hands its running job back at once. The daemons share an SQLite file here (WAL, several
// processes) and, when FFTUNE_TEST_POSTGRES names a server (./fftune.sh test starts one), a fresh
// schema on PostgreSQL.
#include <signal.h>
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "tests/server/daemon_fixture.h"
#include "tests/server/test_postgres.h"

namespace fftune::testing {
namespace {

/// An explicit ΔF search (no axis): target = a 3-tap FIR of a random input, `n` samples.
/// order < 0: the default ranges (d 0..15, m 0..20, n 0..20: 7 056 candidates).
Json search_params(int n, unsigned seed, int order = 2) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(static_cast<std::size_t>(n)), target(static_cast<std::size_t>(n), 0.0);
  for (auto& v : x) v = noise(rng);
  for (std::size_t k = 2; k < x.size(); ++k) target[k] = 0.5 * x[k] - 0.2 * x[k - 1] + 0.1 * x[k - 2];
  Json p = {{"target", target}, {"input", x}, {"sample_time", 2e-4}};
  if (order >= 0) {
    p["d"] = {0, order};
    p["m"] = {0, order};
    p["n"] = {0, order};
  }
  return p;
}

Json job_state(const Daemon& d, std::int64_t id, int wait_s = 0) {
  return body_json(d.get("/api/v1/jobs/" + std::to_string(id) + (wait_s > 0 ? "?wait=" + std::to_string(wait_s) : "")));
}

std::int64_t submit(const Daemon& d, const Json& params) {
  const auto r = d.post_json("/api/v1/jobs", {{"kind", "deltaf_search"}, {"params", params}});
  EXPECT_EQ(r->status, 202) << r->body;
  return body_json(r)["id"];
}

/// The pid in a worker name "host/fftuned-PID/index".
int worker_pid(const Json& worker_json) {
  if (!worker_json.is_string()) return -1;
  const std::string worker = worker_json;
  const auto at = worker.find("fftuned-");
  return at == std::string::npos ? -1 : std::atoi(worker.c_str() + at + 8);
}

/// The iteration an ILC session has stored, read from the SQLite file while no daemon runs.
int sqlite_stored_iteration(const std::string& db_path, int session_id) {
  sqlite3* db = nullptr;
  int iteration = -1;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT iteration FROM ilc_sessions WHERE id = ?", -1, &stmt, nullptr) == SQLITE_OK) {
      sqlite3_bind_int(stmt, 1, session_id);
      if (sqlite3_step(stmt) == SQLITE_ROW) iteration = sqlite3_column_int(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return iteration;
}

/// GetParam(): "sqlite" (one file, several processes) or "postgresql" (a fresh schema).
class JobLeaseTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fftune-lease-XXXXXX";
    dir_ = mkdtemp(tmpl);
    if (GetParam() == "postgresql") {
      if (test_postgres_server().empty()) GTEST_SKIP() << "FFTUNE_TEST_POSTGRES is not set (./fftune.sh pg-start prints one)";
      schema_ = std::make_unique<PostgresSchema>("lease");
      storage_args_ = schema_->storage_args();
    }
  }
  void TearDown() override {
    a_.reset();
    b_.reset();
    schema_.reset();
    std::system(("rm -rf '" + dir_ + "'").c_str());
  }
  std::unique_ptr<Daemon> daemon(const std::string& args) { return std::make_unique<Daemon>(args + storage_args_, dir_); }
  void start_both(const std::string& args) {
    a_ = daemon(args);
    b_ = daemon(args);
    ASSERT_TRUE(a_->running() && b_->running());
  }
  int stored_iteration(int session_id) {
    if (!schema_) return sqlite_stored_iteration(dir_ + "/fftune.db", session_id);
    return std::stoi(schema_->query("SELECT iteration FROM ilc_sessions WHERE id = " + std::to_string(session_id)));
  }
  std::string dir_, storage_args_;
  std::unique_ptr<PostgresSchema> schema_;
  std::unique_ptr<Daemon> a_, b_;
};

TEST_P(JobLeaseTest, TwoDaemonsShareTheQueueAndRunEveryJobOnce) {
  start_both("--workers 1");
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 20; ++i) ids.push_back(submit(i % 2 == 0 ? *a_ : *b_, search_params(1500, 100u + static_cast<unsigned>(i))));
  std::map<int, int> by_pid;
  for (std::int64_t id : ids) {
    const Json j = job_state(*a_, id, 60);
    ASSERT_EQ(j["status"], "succeeded") << j.dump();
    EXPECT_EQ(j["attempts"], 1) << "job " << id << " was claimed more than once";
    ++by_pid[worker_pid(j["worker"])];
  }
  EXPECT_EQ(by_pid.size(), 2u) << "both daemons should have taken jobs";
  int total = 0;
  for (const auto& [pid, n] : by_pid) total += n;
  EXPECT_EQ(total, 20);
  // Every job started exactly once over both logs (they share one log file in this directory).
  const std::string log = a_->log();
  for (std::int64_t id : ids) {
    const std::string started = "job " + std::to_string(id) + " (deltaf_search) started";
    const auto first = log.find(started);
    ASSERT_NE(first, std::string::npos) << id;
    EXPECT_EQ(log.find(started, first + 1), std::string::npos) << "job " << id << " started twice";
  }
}

TEST_P(JobLeaseTest, AJobWhoseDaemonIsKilledIsRetriedByTheOtherWhenItsLeaseExpires) {
  start_both("--workers 1 --job-lease-s 1");
  // The full default search on 6·10⁴ samples: seconds, long enough to be caught running; its result is checked against a run of the same
  // search that nobody interrupted.
  const Json params = search_params(60000, 7u, -1);
  const std::int64_t id = submit(*a_, params);
  Json j;
  for (int i = 0; i < 400; ++i) {
    j = job_state(*a_, id);
    if (j["status"] != "queued") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(j["status"], "running") << j.dump();
  const int holder = worker_pid(j["worker"]);
  Daemon& victim = holder == a_->pid() ? *a_ : *b_;
  Daemon& survivor = holder == a_->pid() ? *b_ : *a_;
  ASSERT_EQ(victim.pid(), holder) << j.dump();
  victim.kill_hard();
  const auto killed = std::chrono::steady_clock::now();

  j = job_state(survivor, id, 60);
  const double retried_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_EQ(j["status"], "succeeded") << j.dump();
  EXPECT_EQ(j["attempts"], 2);
  EXPECT_EQ(worker_pid(j["worker"]), survivor.pid());
  EXPECT_GE(retried_after_s, 0.9) << "taken back before the 1 s lease ran out";
  EXPECT_NE(survivor.log().find("took back 1 job(s) whose worker stopped renewing its lease"), std::string::npos) << survivor.log();

  const std::int64_t again = submit(survivor, params);
  const Json fresh = job_state(survivor, again, 60);
  ASSERT_EQ(fresh["status"], "succeeded");
  EXPECT_EQ(j["result"], fresh["result"]) << "the retried run computes what an uninterrupted one does";
}

TEST_P(JobLeaseTest, ACleanShutdownHandsItsRunningJobBackAtOnceAndTheIlcSessionResumesWhereItWas) {
  a_ = daemon("--workers 1 --job-lease-s 600");
  const int axis = body_json(a_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
  const int ref = body_json(a_->post_json("/api/v1/references", {{"name", "t1"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                                                                 {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.01}}))["id"];
  const Json session = body_json(a_->post_json("/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions", {{"reference_id", ref}, {"max_iterations", 1000}, {"convergence_tolerance", 0}}));
  ASSERT_TRUE(session.contains("id")) << session.dump();
  const std::string path = "/api/v1/ilc-sessions/" + std::to_string(session["id"].get<int>());
  constexpr int kIterations = 150;
  const std::int64_t id = body_json(a_->post_json(path + "/run", {{"iterations", kIterations}}))["job_id"];
  Json j;
  for (int i = 0; i < 1000; ++i) {
    j = job_state(*a_, id);
    if (j["status"] == "running" && j["progress"].get<double>() > 0.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(j["status"], "running") << j.dump();
  EXPECT_EQ(a_->stop(), 0);
  EXPECT_NE(a_->log().find("interrupted by the shutdown; queued again"), std::string::npos) << a_->log();
  const int reached = stored_iteration(session["id"]);
  ASSERT_GT(reached, 0);
  ASSERT_LT(reached, kIterations) << "the run was over before the shutdown; make it longer";

  // With a 10-minute lease, only the hand-back explains a retry within seconds.
  b_ = daemon("--workers 1 --job-lease-s 600");
  j = job_state(*b_, id, 60);
  ASSERT_EQ(j["status"], "succeeded") << j.dump();
  EXPECT_EQ(worker_pid(j["worker"]), b_->pid());
  EXPECT_EQ(j["result"]["iteration"], kIterations);
  EXPECT_EQ(j["attempts"], 1) << "the interrupted attempt is not counted (release_job)";
  // Every iteration once: the second run went on from the iteration the first had stored.
  const Json trials = body_json(b_->get("/api/v1/axes/" + std::to_string(axis) + "/trials?limit=1"));
  EXPECT_EQ(trials["total"], kIterations);
}

INSTANTIATE_TEST_SUITE_P(Backends, JobLeaseTest, ::testing::Values("sqlite", "postgresql"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace fftune::testing
