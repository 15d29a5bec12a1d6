// PostgreSQL restarted under a running fftuned: while it is away every request that needs the
// database is a 503 problem (quickly, not a hang) and nothing else breaks; once it is back the same
// requests succeed, with no restart of fftuned, and what was stored before is there.
// The test runs its own throwaway cluster (it stops and starts it, which the shared test cluster
// of the other suites must not see); it is skipped where PostgreSQL's binaries are missing.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// PostgreSQL's server binaries (initdb, pg_ctl), or "" if not installed.
std::string pg_bindir() {
  for (const char* version : {"17", "16", "15", "14", "13"}) {
    const std::string dir = std::string("/usr/lib/postgresql/") + version + "/bin";
    if (std::filesystem::exists(dir + "/pg_ctl")) return dir;
  }
  return "";
}

/// A cluster in a temporary directory, listening on a Unix socket there only.
class Cluster {
 public:
  Cluster() : bin_(pg_bindir()) {
    if (bin_.empty()) return;
    char tmpl[] = "/tmp/fftune-pgr-XXXXXX";
    dir_ = mkdtemp(tmpl);
    // PostgreSQL refuses to run as root: then it runs as the postgres system user.
    as_owner_ = getuid() == 0 ? "runuser -u postgres -- " : "";
    if (getuid() == 0) sh("chown postgres:postgres '" + dir_ + "'");
    ok_ = sh(as_owner_ + bin_ + "/initdb -D '" + dir_ + "/data' -U fftune -A trust --no-sync > '" + dir_ + "/initdb.log' 2>&1") && start() &&
          sh(as_owner_ + bin_ + "/createdb -h '" + dir_ + "' -U fftune fftune");
  }
  ~Cluster() {
    if (dir_.empty()) return;
    sh(as_owner_ + bin_ + "/pg_ctl -D '" + dir_ + "/data' -m immediate -w stop > /dev/null 2>&1");
    sh("rm -rf '" + dir_ + "'");
  }
  bool ok() const { return ok_; }
  bool available() const { return !bin_.empty(); }
  std::string url() const { return "postgresql://fftune@/fftune?host=" + dir_; }
  bool start() {
    return sh(as_owner_ + bin_ + "/pg_ctl -D '" + dir_ + "/data' -l '" + dir_ + "/server.log' -w -t 60 -o \"-c listen_addresses= -k " + dir_ +
              " -c fsync=off\" start > /dev/null 2>&1");
  }
  bool stop() { return sh(as_owner_ + bin_ + "/pg_ctl -D '" + dir_ + "/data' -m fast -w -t 60 stop > /dev/null 2>&1"); }

 private:
  static bool sh(const std::string& command) { return std::system(command.c_str()) == 0; }
  std::string bin_, dir_, as_owner_;
  bool ok_ = false;
};

TEST(PostgresRestart, RequestsAre503WhileTheDatabaseIsAwayAndSucceedAfterWithoutRestartingFftuned) {
  Cluster cluster;
  if (!cluster.available()) GTEST_SKIP() << "PostgreSQL server binaries are not installed (Debian package postgresql)";
  ASSERT_TRUE(cluster.ok()) << "could not start a throwaway PostgreSQL";
  Daemon d("--storage '" + cluster.url() + "'");
  ASSERT_TRUE(d.running()) << d.log();
  const Json axis = {{"name", "before"}, {"preset", "dai-double-mass"}};
  auto r = d.post_json("/api/v1/axes", axis);
  ASSERT_EQ(r->status, 201) << r->body;

  ASSERT_TRUE(cluster.stop());
  for (int i = 0; i < 3; ++i) {
    const auto start = std::chrono::steady_clock::now();
    r = d.get("/api/v1/axes");
    ASSERT_TRUE(r) << "no answer while the database is away";
    EXPECT_TRUE(is_problem(r, 503)) << r->body;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
    EXPECT_TRUE(is_problem(d.post_json("/api/v1/axes", {{"name", "while away"}, {"preset", "dai-double-mass"}}), 503));
    EXPECT_TRUE(is_problem(d.get("/api/v1/health"), 503));
  }
  // The report pages say so too, without a 5xx other than 503.
  r = d.get("/reports");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;

  ASSERT_TRUE(cluster.start());
  bool back = false;
  for (int i = 0; i < 100 && !back; ++i) {
    r = d.get("/api/v1/health");
    back = r && r->status == 200;
    if (!back) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(back) << "fftuned did not recover after the database came back";
  EXPECT_EQ(body_json(r)["storage"], "postgresql");
  r = d.post_json("/api/v1/axes", {{"name", "after"}, {"preset", "dai-double-mass"}});
  ASSERT_EQ(r->status, 201) << r->body;
  const Json list = body_json(d.get("/api/v1/axes"));
  ASSERT_EQ(list["total"], 2) << "exactly the two axes created while the database was up";
  EXPECT_EQ(list["items"][0]["name"], "after");
  EXPECT_EQ(list["items"][1]["name"], "before");
  EXPECT_TRUE(d.running());
}

}  // namespace
}  // namespace fftune::testing
