#pragma once
/// @file
/// The job runner: a bounded pool of worker threads that take jobs from the queue in the
/// database (Repository::claim_next_job), run them through their kind's handler, and store
/// the outcome. HTTP threads only enqueue (STYLE.md "HTTP threads never run tuning work").
///
/// Several daemons may share one database (PostgreSQL): a worker holds each job it claims under a
/// lease (kDefaultJobLease, --job-lease-s) that a keeper thread renews every third of it; a job
/// whose lease another worker took back (its renewal came too late) is abandoned at the next
/// progress report, without storing an outcome. The keeper also takes back, every half lease, the
/// jobs whose lease ran out anywhere — their daemon died — so they are retried (or failed after
/// kMaxAttempts claims) by whichever daemon is up. A clean shutdown hands its running jobs back at
/// once (they resume after the next start, not counted as an attempt).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/jobs/job_cost.h"
#include "server/jobs/job_schemas.h"
#include "server/json/json_util.h"
#include "storage/repository.h"

namespace fftune::server {

/// Given to a handler.
class JobContext {
 public:
  /// `lost`, when given, is set by the runner when the job's lease was taken back.
  JobContext(storage::Repository& repo, const storage::JobRecord& job, const std::atomic<bool>& stopping,
             const std::atomic<bool>* lost = nullptr)
      : repo_(repo), job_(job), stopping_(stopping), lost_(lost), params_(Json::parse(job.params_json)) {}
  const storage::JobRecord& job() const noexcept { return job_; }
  const Json& params() const noexcept { return params_; }
  /// Stores progress; returns false when the job should stop (cancel requested, the daemon is
  /// shutting down, or the job is no longer this worker's). Handlers pass this to core procedures
  /// as their progress callback.
  bool progress(double fraction, const std::string& message);
  bool stopping() const noexcept { return stopping_.load(); }
  /// Whether the job may go on: false once its cancel is requested, the daemon stops or the
  /// lease is lost. For the inner loops of a long kernel (the ΔF search asks between row blocks
  /// and tasks): thread-safe, and it asks the database at most every 200 ms (storing the last
  /// progress again), so that a cancel takes effect within that plus one block of work.
  bool keep_going();

 private:
  storage::Repository& repo_;
  const storage::JobRecord& job_;
  const std::atomic<bool>& stopping_;
  const std::atomic<bool>* lost_;
  Json params_;
  std::atomic<bool> cancel_seen_{false};
  std::mutex poll_mutex_;
  std::chrono::steady_clock::time_point last_poll_{};  // guarded by poll_mutex_
  double last_fraction_ = 0.0;                         // guarded by poll_mutex_
  std::string last_message_;                           // guarded by poll_mutex_
};

struct JobOutput {
  Json result = Json::object();
  std::vector<storage::NamedSignal> signals;
};

/// A job kind: validates its parameters at submission (so that bad input is a 400 and nothing
/// is stored) and runs them in a worker.
struct JobKind {
  std::string name;
  std::string summary;
  JobSchemas schemas;  ///< JSON Schemas of its params and of JobOutput::result (server/jobs/job_schemas.h)
  /// Returns the normalized parameters and the axis the job concerns; throws ApiError.
  std::function<std::pair<Json, std::optional<std::int64_t>>(const Json& params)> validate;
  /// Runs the job. Throws ApiError/InvalidArgument (→ failed, message kept), Cancelled.
  std::function<JobOutput(JobContext&)> run;
  /// The job's cost, from the params validate returned (server/jobs/job_cost.h); checked against
  /// the runner's budget before the job is queued. Every kind has one.
  std::function<JobCost(const Json& normalized)> cost;
};

/// A job just queued, with what it is expected to take.
struct Submitted {
  storage::JobRecord record;
  JobCost cost;
};

class JobRunner {
 public:
  /// `lease`: how long a claimed job is held without a renewal before any daemon may take it back.
  /// @throws std::invalid_argument if lease < 100 ms.
  JobRunner(storage::Repository& repo, int workers, std::string worker_name,
            std::chrono::milliseconds lease = kDefaultJobLease, JobBudget budget = {});
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  /// Registers a kind (before start()). @throws std::logic_error if it has no cost model.
  void add_kind(JobKind kind);
  const std::map<std::string, JobKind>& kinds() const noexcept { return kinds_; }

  /// Takes back jobs whose lease expired, then starts the workers and the lease keeper.
  void start();
  /// Asks running jobs to stop at their next progress report and joins the workers; jobs cut
  /// short this way are re-queued (they resume after the next start).
  void stop();
  /// Wakes an idle worker (call after enqueuing).
  void notify();

  /// Validates, checks the cost against the budget, and enqueues. @throws ApiError 400 (unknown
  /// kind or bad parameters), 422 (over the budget: job_cost.h).
  Submitted submit(const std::string& kind, const Json& params, const std::string& created_by);
  const JobBudget& budget() const noexcept { return budget_; }

  /// How many jobs this runner's workers have finished (outcome stored); for wait_for_finish.
  std::uint64_t finished_count();
  /// Blocks until a worker of this runner stores a job's outcome after `seen` were counted (as
  /// finished_count or the previous call returned) or `timeout` passes; returns the count then. The long poll of
  /// GET /jobs/{id}?wait= waits here between reads of the job: a job run by this daemon answers
  /// at once, one run by another daemon on the same database at the next poll.
  std::uint64_t wait_for_finish(std::uint64_t seen, std::chrono::milliseconds timeout);

  static constexpr int kMaxAttempts = 3;
  static constexpr std::chrono::milliseconds kDefaultJobLease{30000};

 private:
  /// A job a worker of this runner holds: its worker name and the flag set when its lease is lost.
  struct Held {
    std::string worker;
    std::shared_ptr<std::atomic<bool>> lost;
  };
  void work(int index);
  /// The keeper thread: renews the leases of held jobs, takes back expired ones.
  void keep_leases();
  /// Runs one claimed job to its end and stores the outcome (unless the lease was lost or the
  /// daemon is stopping).
  void run_job(const storage::JobRecord& job, const std::string& worker, const std::shared_ptr<std::atomic<bool>>& lost);

  storage::Repository& repo_;
  int workers_;
  std::string worker_name_;
  std::map<std::string, JobKind> kinds_;
  std::chrono::milliseconds lease_;
  JobBudget budget_;
  std::vector<std::thread> threads_;
  std::thread keeper_;
  std::mutex held_mutex_;
  std::map<storage::Id, Held> held_;  // guarded by held_mutex_
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;  // guarded by mutex_
  bool pending_ = false;          // guarded by mutex_
  std::condition_variable keeper_wake_;  // guarded by mutex_ (the keeper sleeps on it)
  std::condition_variable finished_;     // guarded by mutex_: notified after each stored outcome
  std::uint64_t finished_count_ = 0;     // guarded by mutex_
};

}  // namespace fftune::server
