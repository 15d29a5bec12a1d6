#pragma once
/// @file
/// The job runner: a bounded pool of worker threads that take jobs from the queue in the
/// database (Repository::claim_next_job), run them through their kind's handler, and store
/// the outcome. HTTP threads only enqueue (STYLE.md "HTTP threads never run tuning work").
/// A restart re-queues the jobs a previous process left running.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/jobs/job_schemas.h"
#include "server/json/json_util.h"
#include "storage/repository.h"

namespace fftune::server {

/// Given to a handler.
class JobContext {
 public:
  JobContext(storage::Repository& repo, const storage::JobRecord& job, const std::atomic<bool>& stopping)
      : repo_(repo), job_(job), stopping_(stopping), params_(Json::parse(job.params_json)) {}
  const storage::JobRecord& job() const noexcept { return job_; }
  const Json& params() const noexcept { return params_; }
  /// Stores progress; returns false when the job should stop (cancel requested, or the daemon
  /// is shutting down). Handlers pass this to core procedures as their progress callback.
  bool progress(double fraction, const std::string& message);
  bool stopping() const noexcept { return stopping_.load(); }

 private:
  storage::Repository& repo_;
  const storage::JobRecord& job_;
  const std::atomic<bool>& stopping_;
  Json params_;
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
};

class JobRunner {
 public:
  JobRunner(storage::Repository& repo, int workers, std::string worker_name);
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  /// Registers a kind (before start()).
  void add_kind(JobKind kind);
  const std::map<std::string, JobKind>& kinds() const noexcept { return kinds_; }

  /// Re-queues interrupted jobs, then starts the workers.
  void start();
  /// Asks running jobs to stop at their next progress report and joins the workers; jobs cut
  /// short this way are re-queued (they resume after the next start).
  void stop();
  /// Wakes an idle worker (call after enqueuing).
  void notify();

  /// Validates and enqueues. @throws ApiError 400 (unknown kind or bad parameters).
  storage::JobRecord submit(const std::string& kind, const Json& params, const std::string& created_by);

  static constexpr int kMaxAttempts = 3;
  /// How long a claimed job is held without a renewal before any daemon may take it back
  /// (Repository::requeue_expired_jobs).
  static constexpr std::chrono::milliseconds kJobLease{30000};

 private:
  void work(int index);

  storage::Repository& repo_;
  int workers_;
  std::string worker_name_;
  std::map<std::string, JobKind> kinds_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;  // guarded by mutex_
  bool pending_ = false;          // guarded by mutex_
};

}  // namespace fftune::server
