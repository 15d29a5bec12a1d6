#include "server/jobs/job_runner.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>
#include <stdexcept>

#include "core/common/error.h"
#include "core/ilc/procedures.h"
#include "server/http/problem.h"

namespace fftune::server {

bool JobContext::progress(double fraction, const std::string& message) {
  {
    std::lock_guard lock(poll_mutex_);
    last_fraction_ = fraction;
    last_message_ = message;
    last_poll_ = std::chrono::steady_clock::now();
  }
  const bool cancel = repo_.update_job_progress(job_.id, job_.worker, fraction, message);
  if (cancel) cancel_seen_ = true;
  return !cancel && !stopping_.load() && !(lost_ != nullptr && lost_->load());
}

bool JobContext::keep_going() {
  if (cancel_seen_.load() || stopping_.load() || (lost_ != nullptr && lost_->load())) return false;
  double fraction = 0.0;
  std::string message;
  {
    std::unique_lock lock(poll_mutex_, std::try_to_lock);  // one thread asks; the others go on
    if (!lock.owns_lock()) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll_ < std::chrono::milliseconds(200)) return true;
    last_poll_ = now;
    fraction = last_fraction_;
    message = last_message_;
  }
  if (repo_.update_job_progress(job_.id, job_.worker, fraction, message)) cancel_seen_ = true;
  return !cancel_seen_.load();
}

JobRunner::JobRunner(storage::Repository& repo, int workers, std::string worker_name, std::chrono::milliseconds lease, JobBudget budget)
    : repo_(repo), workers_(std::max(1, workers)), worker_name_(std::move(worker_name)), lease_(lease), budget_(budget) {
  if (lease < std::chrono::milliseconds(100)) throw std::invalid_argument("a job lease must be at least 100 ms (got " + std::to_string(lease.count()) + " ms)");
}

JobRunner::~JobRunner() { stop(); }

void JobRunner::add_kind(JobKind kind) {
  if (!kind.cost) throw std::logic_error("job kind " + kind.name + " has no cost model");
  close_object_schemas(kind.schemas.params);
  kinds_.emplace(kind.name, std::move(kind));
}

void JobRunner::start() {
  const int requeued = repo_.requeue_expired_jobs(kMaxAttempts);
  if (requeued > 0) spdlog::warn("{} job(s) whose worker stopped renewing its lease were re-queued or failed", requeued);
  stopping_ = false;
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this, i] { work(i); });
  keeper_ = std::thread([this] { keep_leases(); });
}

void JobRunner::stop() {
  if (threads_.empty()) return;
  stopping_ = true;
  wake_.notify_all();
  keeper_wake_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
  keeper_.join();
  // The jobs the shutdown cut short were handed back by their workers (run_job: release_job).
}

void JobRunner::keep_leases() {
  const auto renew_every = std::max(std::chrono::milliseconds(20), lease_ / 3);
  const auto reap_every = std::max(std::chrono::milliseconds(50), lease_ / 2);
  auto last_reap = std::chrono::steady_clock::now();
  while (!stopping_) {
    {
      std::unique_lock lock(mutex_);
      keeper_wake_.wait_for(lock, renew_every, [this] { return stopping_.load(); });
    }
    if (stopping_) break;
    std::vector<std::pair<storage::Id, Held>> held;
    {
      std::lock_guard lock(held_mutex_);
      held.assign(held_.begin(), held_.end());
    }
    for (const auto& [id, h] : held) {
      try {
        if (!repo_.renew_job_lease(id, h.worker, lease_)) {
          spdlog::warn("job {} is no longer {}'s (its lease was taken back or it was deleted); abandoning it", id, h.worker);
          h.lost->store(true);
        }
      } catch (const std::exception& e) {
        // The database is away: keep running; if it stays away past the lease, the job is lost.
        spdlog::error("could not renew the lease of job {}: {}", id, e.what());
      }
    }
    if (std::chrono::steady_clock::now() - last_reap >= reap_every) {
      last_reap = std::chrono::steady_clock::now();
      try {
        const int requeued = repo_.requeue_expired_jobs(kMaxAttempts);
        if (requeued > 0) {
          spdlog::warn("took back {} job(s) whose worker stopped renewing its lease", requeued);
          notify();
        }
      } catch (const std::exception& e) {
        spdlog::error("could not take back expired jobs: {}", e.what());
      }
    }
  }
}

void JobRunner::notify() {
  {
    std::lock_guard lock(mutex_);
    pending_ = true;
  }
  wake_.notify_one();
}

std::uint64_t JobRunner::finished_count() {
  std::lock_guard lock(mutex_);
  return finished_count_;
}

std::uint64_t JobRunner::wait_for_finish(std::uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  finished_.wait_for(lock, timeout, [&] { return finished_count_ != seen; });
  return finished_count_;
}

Submitted JobRunner::submit(const std::string& kind, const Json& params, const std::string& created_by) {
  const auto it = kinds_.find(kind);
  if (it == kinds_.end()) {
    std::string known;
    for (const auto& [name, _] : kinds_) known += (known.empty() ? "" : ", ") + name;
    throw ApiError::bad_request("unknown job kind '" + kind + "'; known: " + known, "kind");
  }
  if (!params.is_object()) throw ApiError::bad_request("must be an object", "params");
  if (const auto unknown = first_unknown_field(params, it->second.schemas.params, "params")) {
    if (unknown->read_only) throw ApiError::bad_request("is set by fftuned when it stores the job; do not send it", unknown->path);
    throw ApiError::bad_request("unknown field of a " + kind + " job" + (unknown->known.empty() ? std::string() : "; known: " + unknown->known),
                                unknown->path);
  }
  auto [normalized, axis_id] = it->second.validate(params);
  const JobCost cost = it->second.cost(normalized);
  require_within_budget(cost, budget_, kind);
  storage::NewJob job{kind, dump(normalized), axis_id, created_by};
  storage::JobRecord record = repo_.create_job(job);
  notify();
  return {std::move(record), cost};
}

void JobRunner::work(int index) {
  const std::string name = worker_name_ + "/" + std::to_string(index);
  while (!stopping_) {
    std::optional<storage::JobRecord> job;
    try {
      job = repo_.claim_next_job(name, lease_);
    } catch (const std::exception& e) {
      spdlog::error("job queue unavailable: {}", e.what());
    }
    if (!job) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(500), [this] { return pending_ || stopping_.load(); });
      pending_ = false;
      continue;
    }
    auto lost = std::make_shared<std::atomic<bool>>(false);
    {
      std::lock_guard lock(held_mutex_);
      held_[job->id] = Held{name, lost};
    }
    run_job(*job, name, lost);
    std::lock_guard lock(held_mutex_);
    held_.erase(job->id);
  }
}

void JobRunner::run_job(const storage::JobRecord& job, const std::string& worker, const std::shared_ptr<std::atomic<bool>>& lost) {
  const auto start = std::chrono::steady_clock::now();
  spdlog::info("job {} ({}) started on {} (attempt {})", job.id, job.kind, worker, job.attempts);
  std::string status = "succeeded", error;
  JobOutput output;
  try {
    const auto it = kinds_.find(job.kind);
    if (it == kinds_.end()) throw std::runtime_error("this build has no job kind '" + job.kind + "'");
    JobContext context(repo_, job, stopping_, lost.get());
    output = it->second.run(context);
  } catch (const Cancelled&) {
    if (lost->load()) {
      spdlog::warn("job {} abandoned: its lease went to another worker", job.id);
      return;
    }
    if (stopping_) {
      // Hand it back at once, the interrupted attempt not counted.
      try {
        if (repo_.release_job(job.id, worker, "interrupted by the shutdown of " + worker + "; queued again")) {
          spdlog::info("job {} interrupted by the shutdown; queued again", job.id);
        }
      } catch (const std::exception& e) {
        spdlog::error("could not hand back job {}: {} (it is taken back when its lease expires)", job.id, e.what());
      }
      return;
    }
    status = "cancelled";
    error = "cancelled on request";
  } catch (const ApiError& e) {
    status = "failed";
    error = e.field().empty() ? e.what() : e.field() + ": " + e.what();
  } catch (const InvalidArgument& e) {
    status = "failed";
    error = e.what();
  } catch (const std::exception& e) {
    status = "failed";
    error = e.what();
    spdlog::error("job {} failed: {}", job.id, e.what());
  }
  if (lost->load()) {
    spdlog::warn("job {} finished after its lease went to another worker; its outcome is dropped", job.id);
    return;
  }
  try {
    repo_.finish_job(job.id, worker, status, dump(output.result), error, output.signals);
  } catch (const std::exception& e) {
    spdlog::error("could not store the outcome of job {}: {}", job.id, e.what());
  }
  {
    std::lock_guard lock(mutex_);
    ++finished_count_;
  }
  finished_.notify_all();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("job {} ({}) {} in {:.2f} s{}", job.id, job.kind, status, s, error.empty() ? "" : ": " + error);
}

}  // namespace fftune::server
