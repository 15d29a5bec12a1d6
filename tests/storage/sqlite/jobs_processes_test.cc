// The job queue of one SQLite file claimed by two real processes: every job exactly once (the
// threads and repositories of one process: tests/storage/jobs_concurrency_test.cc).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

class SqliteJobProcesses : public SqliteFixture {
 protected:
  static constexpr int kJobs = 300;
  void SetUp() override {
    SqliteFixture::SetUp();
    for (int i = 0; i < kJobs; ++i) created_.push_back(repo_->create_job(make_job()).id);
  }
  std::vector<Id> created_;
};

// --- Two real processes -------------------------------------------------------------------------
// The test binary runs itself twice in a helper mode (the disabled test below, selected by
// --gtest_filter and given its files through the environment). Each child opens its own
// repository, reports ready, waits for the go file, then claims until the queue is empty and
// writes the ids it got. Only SQLite's file locks stand between the two.

constexpr const char* kChildDb = "FFTUNE_TEST_CLAIM_DB";
constexpr const char* kChildDir = "FFTUNE_TEST_CLAIM_DIR";
constexpr const char* kChildName = "FFTUNE_TEST_CLAIM_NAME";

bool wait_for_file(const std::filesystem::path& path, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!std::filesystem::exists(path)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

TEST(DISABLED_SqliteJobClaimChild, ClaimsUntilTheQueueIsEmpty) {
  const char* db = std::getenv(kChildDb);
  const char* dir = std::getenv(kChildDir);
  const char* name = std::getenv(kChildName);
  if (db == nullptr || dir == nullptr || name == nullptr) GTEST_SKIP() << "helper of TwoProcessesClaim…";
  sqlite::SqliteRepository repo(db);
  std::ofstream(std::filesystem::path(dir) / (std::string(name) + ".ready")).put('\n');
  ASSERT_TRUE(wait_for_file(std::filesystem::path(dir) / "go", std::chrono::seconds(30)));
  std::vector<Id> claimed;
  while (const std::optional<JobRecord> job = repo.claim_next_job(name, kLease)) claimed.push_back(job->id);
  std::ofstream out(std::filesystem::path(dir) / (std::string(name) + ".ids"));
  for (const Id id : claimed) out << id << '\n';
}

/// Starts this test binary in helper mode. @return its pid.
pid_t spawn_claimer(const std::filesystem::path& db, const std::filesystem::path& dir, const std::string& name) {
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  std::vector<std::string> args = {exe, "--gtest_filter=DISABLED_SqliteJobClaimChild.*",
                                   "--gtest_also_run_disabled_tests"};
  std::vector<std::string> env = {std::string(kChildDb) + "=" + db.string(),
                                  std::string(kChildDir) + "=" + dir.string(), std::string(kChildName) + "=" + name};
  for (char** variable = environ; *variable != nullptr; ++variable) env.emplace_back(*variable);
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (std::string& variable : env) envp.push_back(variable.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = (dir / (name + ".log")).string();
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("posix_spawn failed: " + std::to_string(rc));
  return pid;
}

TEST_F(SqliteJobProcesses, TwoProcessesOnOneFileClaimEachJobExactlyOnce) {
  const std::vector<std::string> names = {"process-a", "process-b"};
  std::vector<pid_t> pids;
  for (const std::string& name : names) pids.push_back(spawn_claimer(db_path(), dir_.path(), name));
  for (const std::string& name : names) {
    EXPECT_TRUE(wait_for_file(dir_.path() / (name + ".ready"), std::chrono::seconds(30))) << name;
  }
  std::ofstream(dir_.path() / "go").put('\n');
  for (const pid_t pid : pids) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "helper process failed, status " << status;
  }
  std::vector<Id> claimed;
  for (const std::string& name : names) {
    std::ifstream in(dir_.path() / (name + ".ids"));
    EXPECT_TRUE(in) << name << " wrote no ids";
    for (Id id = 0; in >> id;) claimed.push_back(id);
  }
  EXPECT_EQ(claimed.size(), created_.size());
  std::sort(claimed.begin(), claimed.end());
  EXPECT_EQ(std::adjacent_find(claimed.begin(), claimed.end()), claimed.end()) << "a job was claimed twice";
  EXPECT_EQ(claimed, created_);
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE status = 'running' AND attempts = 1"),
            std::to_string(created_.size()));
}

}  // namespace
}  // namespace fftune::storage::testing
