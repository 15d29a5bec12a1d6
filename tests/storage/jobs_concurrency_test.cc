// Repository (every backend): the job queue under concurrent workers — every job is claimed exactly
// once, by threads of one repository and by two repositories on one database (as two daemons
// would); workers that die are replaced and no job succeeds twice.
#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class JobConcurrency : public RepositoryTest {
 protected:
  static constexpr int kJobs = 100;

  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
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
    RawAccess& raw = database();
    EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE status = 'running' AND attempts = 1"), std::to_string(kJobs));
  }

  std::vector<Id> created_;
};

TEST_P(JobConcurrency, FourThreadsClaimEachOfAHundredJobsExactlyOnce) {
  Repository* repo = repo_.get();
  expect_each_claimed_once(claim_all({repo, repo, repo, repo}));
  EXPECT_FALSE(repo_->claim_next_job("late", kLease));
}

TEST_P(JobConcurrency, TwoRepositoriesOnOneDatabaseClaimEachJobExactlyOnce) {
  // Two repositories share nothing but the database: separate pools (and, for SQLite, write
  // mutexes), so only the database keeps them apart, as between two daemons.
  const std::unique_ptr<Repository> other = open();
  Repository* first = repo_.get();
  Repository* second = other.get();
  expect_each_claimed_once(claim_all({first, second, first, second}));
}

TEST_P(JobConcurrency, ClaimsInterleavedWithNewJobsLoseNone) {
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

TEST_P(JobConcurrency, WorkersThatDieAreReplacedAndNoJobSucceedsTwice) {
  // Three healthy workers renew and finish; one "dies" holding ten jobs (never renews or
  // finishes them); a reaper takes expired leases back all the while. Every job must end succeeded,
  // exactly one finish_job per job must have been accepted, and no stale finish may pass.
  // Long enough that a healthy worker, descheduled between its claim and its renewal on a loaded
  // machine, rarely loses its job (if it does, the job is claimed again: still finished once).
  constexpr auto kWorkerLease = std::chrono::milliseconds(200);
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
  RawAccess& raw = database();
  EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE status = 'succeeded'"), std::to_string(kJobs));
  EXPECT_GE(std::stoi(raw.text("SELECT count(*) FROM jobs WHERE attempts > 1")), 10);  // the abandoned ones
  EXPECT_EQ(raw.text("SELECT count(*) FROM jobs WHERE result_json LIKE '%dying%'"), "0");
}

FFTUNE_ON_EVERY_BACKEND(JobConcurrency);

}  // namespace
}  // namespace fftune::storage::testing
