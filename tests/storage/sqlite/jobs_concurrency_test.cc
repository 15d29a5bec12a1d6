// The job queue under concurrent workers: every job is claimed exactly once, by threads of one
// repository and by two repositories on one file (as two processes would).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

class SqliteJobConcurrency : public SqliteFixture {
 protected:
  static constexpr int kJobs = 100;

  void SetUp() override {
    SqliteFixture::SetUp();
    for (int i = 0; i < kJobs; ++i) created_.push_back(repo_->create_job(make_job()).id);
  }

  /// Runs one worker thread per repository entry, each claiming until the queue is empty.
  /// @return every claimed id, in claim order per worker, concatenated.
  std::vector<Id> claim_all(const std::vector<Repository*>& workers) {
    std::mutex mutex;
    std::vector<Id> claimed;
    std::atomic<int> failures{0};
    std::vector<std::thread> threads;
    for (std::size_t w = 0; w < workers.size(); ++w) {
      threads.emplace_back([&, w] {
        const std::string name = "worker-" + std::to_string(w);
        try {
          while (const std::optional<JobRecord> job = workers[w]->claim_next_job(name, kLease)) {
            EXPECT_EQ(job->worker, name);
            EXPECT_EQ(job->attempts, 1);
            std::lock_guard lock(mutex);
            claimed.push_back(job->id);
          }
        } catch (const std::exception& error) {
          ++failures;
          ADD_FAILURE() << name << ": " << error.what();
        }
      });
    }
    for (std::thread& thread : threads) thread.join();
    EXPECT_EQ(failures, 0);
    return claimed;
  }

  void expect_each_claimed_once(std::vector<Id> claimed) {
    EXPECT_EQ(claimed.size(), static_cast<std::size_t>(kJobs));
    std::sort(claimed.begin(), claimed.end());
    EXPECT_EQ(std::adjacent_find(claimed.begin(), claimed.end()), claimed.end()) << "a job was claimed twice";
    EXPECT_EQ(claimed, created_);
    RawDb raw(db_path());
    EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE status = 'running' AND attempts = 1"), std::to_string(kJobs));
  }

  std::vector<Id> created_;
};

TEST_F(SqliteJobConcurrency, FourThreadsClaimEachOfAHundredJobsExactlyOnce) {
  Repository* repo = repo_.get();
  expect_each_claimed_once(claim_all({repo, repo, repo, repo}));
  EXPECT_FALSE(repo_->claim_next_job("late", kLease));
}

TEST_F(SqliteJobConcurrency, TwoRepositoriesOnOneFileClaimEachJobExactlyOnce) {
  // Two SqliteRepository instances share nothing but the file: separate pools and write mutexes,
  // so only SQLite's write lock keeps them apart, as between two processes.
  const std::unique_ptr<sqlite::SqliteRepository> other = open();
  Repository* first = repo_.get();
  Repository* second = other.get();
  expect_each_claimed_once(claim_all({first, second, first, second}));
}

TEST_F(SqliteJobConcurrency, ClaimsInterleavedWithNewJobsLoseNone) {
  std::atomic<bool> producing{true};
  std::vector<Id> produced;
  std::thread producer([&] {
    for (int i = 0; i < 50; ++i) produced.push_back(repo_->create_job(make_job("late")).id);
    producing = false;
  });
  std::mutex mutex;
  std::vector<Id> claimed;
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w) {
    workers.emplace_back([&] {
      for (;;) {
        const bool still_producing = producing;  // read before claiming: an empty queue then means done
        const std::optional<JobRecord> job = repo_->claim_next_job("w", kLease);
        if (job) {
          std::lock_guard lock(mutex);
          claimed.push_back(job->id);
        } else if (!still_producing) {
          return;
        }
      }
    });
  }
  producer.join();
  for (std::thread& worker : workers) worker.join();
  std::set<Id> distinct(claimed.begin(), claimed.end());
  EXPECT_EQ(distinct.size(), claimed.size());
  EXPECT_EQ(claimed.size(), static_cast<std::size_t>(kJobs + 50));
}

TEST_F(SqliteJobConcurrency, WorkersThatDieAreReplacedAndNoJobSucceedsTwice) {
  // Three healthy workers renew and finish; one "dies" holding ten jobs (never renews or
  // finishes them); a reaper takes expired leases back all the while. Every job must end succeeded,
  // exactly one finish_job per job must have been accepted, and no stale finish may pass.
  constexpr auto kWorkerLease = std::chrono::milliseconds(60);
  std::mutex mutex;
  std::map<Id, int> accepted;  // successful finish_job calls per job
  std::atomic<int> refused{0};
  std::atomic<bool> done{false};
  std::atomic<int> failures{0};
  const auto healthy = [&](const std::string& name) {
    try {
      while (!done) {
        const std::optional<JobRecord> job = repo_->claim_next_job(name, kWorkerLease);
        if (!job) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        if (!repo_->renew_job_lease(job->id, name, kWorkerLease)) continue;
        if (repo_->update_job_progress(job->id, name, 0.5, "half")) continue;
        try {
          repo_->finish_job(job->id, name, "succeeded", R"({"by":")" + name + "\"}", "", {});
          std::lock_guard lock(mutex);
          ++accepted[job->id];
        } catch (const StorageError& error) {
          if (error.kind() != StorageError::Kind::kConflict) throw;
          ++refused;
        }
      }
    } catch (const std::exception& error) {
      ++failures;
      ADD_FAILURE() << name << ": " << error.what();
    }
  };
  // The dying worker claims its ten first, so that they are surely abandoned.
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(repo_->claim_next_job("dying", kWorkerLease));
  std::vector<std::thread> threads;
  for (int w = 0; w < 3; ++w) threads.emplace_back(healthy, "healthy-" + std::to_string(w));
  threads.emplace_back([&] {
    try {
      while (!done) {
        repo_->requeue_expired_jobs(5);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    } catch (const std::exception& error) {
      ++failures;
      ADD_FAILURE() << "reaper: " << error.what();
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    JobQuery succeeded;
    succeeded.status = "succeeded";
    if (repo_->list_jobs(succeeded).total == kJobs) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  done = true;
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(accepted.size(), static_cast<std::size_t>(kJobs));
  for (const auto& [id, count] : accepted) EXPECT_EQ(count, 1) << "job " << id;
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE status = 'succeeded'"), std::to_string(kJobs));
  EXPECT_GE(std::stoi(raw.text("SELECT count(*) FROM jobs WHERE attempts > 1")), 10);  // the abandoned ones
  EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE result_json LIKE '%dying%'"), "0");
}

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

TEST_F(SqliteJobConcurrency, TwoProcessesOnOneFileClaimEachJobExactlyOnce) {
  for (int i = kJobs; i < 3 * kJobs; ++i) created_.push_back(repo_->create_job(make_job()).id);  // 300 in all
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
