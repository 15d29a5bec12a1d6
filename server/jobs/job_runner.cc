#include "server/jobs/job_runner.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "core/common/error.h"
#include "core/ilc/procedures.h"
#include "server/http/problem.h"

namespace fftune::server {

bool JobContext::progress(double fraction, const std::string& message) {
  const bool cancel = repo_.update_job_progress(job_.id, job_.worker, fraction, message);
  return !cancel && !stopping_.load();
}

JobRunner::JobRunner(storage::Repository& repo, int workers, std::string worker_name)
    : repo_(repo), workers_(std::max(1, workers)), worker_name_(std::move(worker_name)) {}

JobRunner::~JobRunner() { stop(); }

void JobRunner::add_kind(JobKind kind) { kinds_.emplace(kind.name, std::move(kind)); }

void JobRunner::start() {
  const int requeued = repo_.requeue_expired_jobs(kMaxAttempts);
  if (requeued > 0) spdlog::warn("{} job(s) interrupted by the last shutdown were re-queued or failed", requeued);
  stopping_ = false;
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this, i] { work(i); });
}

void JobRunner::stop() {
  if (threads_.empty()) return;
  stopping_ = true;
  wake_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
  // Jobs stopped by the shutdown are still "running": queue them again for the next start.
  const int requeued = repo_.requeue_expired_jobs(kMaxAttempts + 1);
  if (requeued > 0) spdlog::info("{} running job(s) re-queued for the next start", requeued);
}

void JobRunner::notify() {
  {
    std::lock_guard lock(mutex_);
    pending_ = true;
  }
  wake_.notify_one();
}

storage::JobRecord JobRunner::submit(const std::string& kind, const Json& params, const std::string& created_by) {
  const auto it = kinds_.find(kind);
  if (it == kinds_.end()) {
    std::string known;
    for (const auto& [name, _] : kinds_) known += (known.empty() ? "" : ", ") + name;
    throw ApiError::bad_request("unknown job kind '" + kind + "'; known: " + known, "kind");
  }
  if (!params.is_object()) throw ApiError::bad_request("must be an object", "params");
  auto [normalized, axis_id] = it->second.validate(params);
  storage::NewJob job{kind, dump(normalized), axis_id, created_by};
  storage::JobRecord record = repo_.create_job(job);
  notify();
  return record;
}

void JobRunner::work(int index) {
  const std::string name = worker_name_ + "/" + std::to_string(index);
  while (!stopping_) {
    std::optional<storage::JobRecord> job;
    try {
      job = repo_.claim_next_job(name, kJobLease);
    } catch (const std::exception& e) {
      spdlog::error("job queue unavailable: {}", e.what());
    }
    if (!job) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(500), [this] { return pending_ || stopping_.load(); });
      pending_ = false;
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    spdlog::info("job {} ({}) started on {}", job->id, job->kind, name);
    std::string status = "succeeded", error;
    JobOutput output;
    try {
      const auto it = kinds_.find(job->kind);
      if (it == kinds_.end()) throw std::runtime_error("this build has no job kind '" + job->kind + "'");
      JobContext context(repo_, *job, stopping_);
      output = it->second.run(context);
    } catch (const Cancelled&) {
      if (stopping_) {
        spdlog::info("job {} interrupted by the shutdown; it will be re-queued", job->id);
        continue;  // left running: stop() re-queues it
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
      spdlog::error("job {} failed: {}", job->id, e.what());
    }
    try {
      repo_.finish_job(job->id, name, status, dump(output.result), error, output.signals);
    } catch (const std::exception& e) {
      spdlog::error("could not store the outcome of job {}: {}", job->id, e.what());
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    spdlog::info("job {} ({}) {} in {:.2f} s{}", job->id, job->kind, status, s, error.empty() ? "" : ": " + error);
  }
}

}  // namespace fftune::server
