// SqliteRepository: the job queue and the jobs' result signals.
//
// Claim protocol (docs/storage.md "Job queue"): a job changes hands only inside a BEGIN IMMEDIATE
// transaction, which holds the database's single write lock from its first statement. Reading the
// oldest queued job and marking it running happen under that lock, so no other thread or process
// can claim it in between. The claim carries a lease (lease_expires_at, the process's system clock
// + lease, as ISO 8601 text that compares in time order); the worker renews it while it runs, and
// requeue_expired_jobs takes back the jobs whose lease ran out. Every write a worker makes to its
// job (progress, finish) is guarded by "status = 'running' AND worker = ?", so a worker whose job
// was taken back can no longer touch it.
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

namespace {

constexpr const char* kJobColumns =
    "id, kind, params_json, axis_id, status, progress, message, error, result_json, cancel_requested, worker, "
    "attempts, created_at, created_by, started_at, finished_at, updated_at, lease_expires_at";

JobRecord read_job(const Statement& row) {
  JobRecord job;
  job.id = row.column_int64(0);
  job.kind = row.column_text(1);
  job.params_json = row.column_text(2);
  job.axis_id = row.column_optional_int64(3);
  job.status = row.column_text(4);
  job.progress = row.column_double(5);
  job.message = row.column_text(6);
  job.error = row.column_text(7);
  job.result_json = row.column_text(8);
  job.cancel_requested = row.column_int64(9) != 0;
  job.worker = row.column_text(10);
  job.attempts = static_cast<int>(row.column_int64(11));
  job.stamp.created_at = row.column_text(12);
  job.stamp.created_by = row.column_text(13);
  job.started_at = row.column_text(14);  // NULL until claimed → ""
  job.finished_at = row.column_text(15);  // NULL until terminal → ""
  job.updated_at = row.column_text(16);
  job.lease_expires_at = row.column_text(17);  // NULL unless running → ""
  return job;
}

/// A running job whose lease has run out.
struct ExpiredJob {
  Id id = 0;
  std::string worker;
  int attempts = 0;
  bool cancel_requested = false;
};

/// Who holds a job: its status and worker, or nullopt if there is no such job.
struct JobHolder {
  std::string status;
  std::string worker;
  bool cancel_requested = false;
};

std::optional<JobHolder> job_holder(Connection& connection, Id id) {
  auto select = connection.prepare("SELECT status, worker, cancel_requested FROM jobs WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return JobHolder{select->column_text(0), select->column_text(1), select->column_int64(2) != 0};
}

/// The job's status, or nullopt if there is no such job.
std::optional<std::string> job_status(Connection& connection, Id id) {
  std::optional<JobHolder> holder = job_holder(connection, id);
  if (!holder) return std::nullopt;
  return holder->status;
}

/// The lease deadline: the process's system clock (not the injected Clock) + lease.
std::string lease_deadline(std::chrono::milliseconds lease) {
  return format_utc_iso8601(std::chrono::system_clock::now() + lease);
}

}  // namespace

std::optional<JobRecord> find_job(Connection& connection, Id id) {
  auto select = connection.prepare(std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_job(*select);
}

JobRecord SqliteRepository::create_job(const NewJob& job) {
  JobRecord record;
  record.kind = job.kind;
  record.params_json = job.params_json;
  record.axis_id = job.axis_id;
  record.status = "queued";
  record.result_json = "{}";
  record.id = write([this, &record, &job](Connection& connection) {
    if (job.axis_id && !row_exists(connection, "axes", *job.axis_id)) {
      throw StorageError(StorageError::Kind::kConflict,
                         "axis " + std::to_string(*job.axis_id) + " does not exist (job not stored)");
    }
    record.stamp = Stamp{clock_(), job.created_by};
    record.updated_at = record.stamp.created_at;
    auto insert = connection.prepare(
        "INSERT INTO jobs (kind, params_json, axis_id, status, created_at, created_by, updated_at) "
        "VALUES (?, ?, ?, 'queued', ?, ?, ?)");
    insert->bind_text(1, record.kind);
    insert->bind_text(2, record.params_json);
    insert->bind_optional_int64(3, record.axis_id);
    insert->bind_text(4, record.stamp.created_at);
    insert->bind_text(5, record.stamp.created_by);
    insert->bind_text(6, record.updated_at);
    insert->run();
    return connection.last_insert_rowid();
  });
  return record;
}

std::optional<JobRecord> SqliteRepository::get_job(Id id) {
  return read([id](Connection& connection) { return find_job(connection, id); });
}

std::optional<std::string> SqliteRepository::get_job_status(Id id) {
  return read([id](Connection& connection) -> std::optional<std::string> {
    auto select = connection.prepare("SELECT status FROM jobs WHERE id = ?");
    select->bind_int64(1, id);
    if (!select->step()) return std::nullopt;
    return select->column_text(0);
  });
}

Page<JobRecord> SqliteRepository::list_jobs(const JobQuery& query) {
  Filter filter;
  if (query.kind) filter.add("kind = ?", *query.kind);
  if (query.status) filter.add("status = ?", *query.status);
  if (query.axis_id) filter.add("axis_id = ?", *query.axis_id);
  add_stamp_filter(filter, query.stamp);
  return read([&](Connection& connection) {
    return list_page<JobRecord>(connection, "jobs", kJobColumns, filter, query.limit, query.offset, read_job);
  });
}

std::optional<JobRecord> SqliteRepository::claim_next_job(const std::string& worker, std::chrono::milliseconds lease) {
  require_positive_lease(lease.count(), "claim_next_job");
  // Idle workers poll: look without the write lock first, so that polling never blocks writers.
  // The answer is only a hint; the claim below decides under the lock.
  const bool any_queued = read([](Connection& connection) {
    auto query = connection.prepare("SELECT 1 FROM jobs WHERE status = 'queued' LIMIT 1");
    return query->step();
  });
  if (!any_queued) return std::nullopt;
  return write([this, &worker, lease](Connection& connection) -> std::optional<JobRecord> {
    Id id = 0;
    {
      auto next = connection.prepare("SELECT id FROM jobs WHERE status = 'queued' ORDER BY id LIMIT 1");
      if (!next->step()) return std::nullopt;  // claimed meanwhile by another thread or process
      id = next->column_int64(0);
    }
    const std::string now = clock_();
    {
      auto claim = connection.prepare(
          "UPDATE jobs SET status = 'running', worker = ?, started_at = ?, updated_at = ?, lease_expires_at = ?, "
          "attempts = attempts + 1, progress = 0, message = '' WHERE id = ? AND status = 'queued'");
      claim->bind_text(1, worker);
      claim->bind_text(2, now);
      claim->bind_text(3, now);
      claim->bind_text(4, lease_deadline(lease));  // taken under the lock
      claim->bind_int64(5, id);
      claim->run();
    }
    if (connection.changes() != 1) {
      throw StorageError(StorageError::Kind::kInternal, "sqlite: claiming job " + std::to_string(id) + " changed no row");
    }
    return find_job(connection, id);
  });
}

bool SqliteRepository::renew_job_lease(Id id, const std::string& worker, std::chrono::milliseconds lease) {
  require_positive_lease(lease.count(), "renew_job_lease");
  return write([id, &worker, lease](Connection& connection) {
    auto renew = connection.prepare(
        "UPDATE jobs SET lease_expires_at = ? WHERE id = ? AND status = 'running' AND worker = ?");
    renew->bind_text(1, lease_deadline(lease));
    renew->bind_int64(2, id);
    renew->bind_text(3, worker);
    renew->run();
    return connection.changes() == 1;
  });
}

bool SqliteRepository::update_job_progress(Id id, const std::string& worker, double progress,
                                           const std::string& message) {
  return write([this, id, &worker, progress, &message](Connection& connection) {
    const std::optional<JobHolder> holder = job_holder(connection, id);
    if (!holder || holder->status != "running" || holder->worker != worker) return true;  // not its job: stop
    auto update = connection.prepare(
        "UPDATE jobs SET progress = coalesce(?, progress), message = ?, updated_at = ? WHERE id = ?");
    if (std::isnan(progress)) {
      update->bind_null(1);  // keeps the stored progress
    } else {
      update->bind_double(1, std::clamp(progress, 0.0, 1.0));
    }
    update->bind_text(2, message);
    update->bind_text(3, clock_());
    update->bind_int64(4, id);
    update->run();
    return holder->cancel_requested;
  });
}

void SqliteRepository::finish_job(Id id, const std::string& worker, const std::string& status,
                                  const std::string& result_json, const std::string& error,
                                  const std::vector<NamedSignal>& signals) {
  require_terminal_status(status);
  require_unique_names(signals);
  write([this, id, &worker, &status, &result_json, &error, &signals](Connection& connection) {
    const std::optional<JobHolder> holder = job_holder(connection, id);
    if (!holder) throw StorageError(StorageError::Kind::kConflict, missing_job_message(id));
    if (holder->status != "running") {
      throw StorageError(StorageError::Kind::kConflict, job_not_running_message(id, holder->status, worker));
    }
    if (holder->worker != worker) {
      throw StorageError(StorageError::Kind::kConflict, job_held_by_other_message(id, holder->worker, worker));
    }
    const std::string now = clock_();
    {
      auto update = connection.prepare(
          "UPDATE jobs SET status = ?, result_json = coalesce(?, result_json), error = ?, "
          "progress = coalesce(?, progress), finished_at = ?, updated_at = ?, lease_expires_at = NULL WHERE id = ?");
      update->bind_text(1, status);
      if (result_json.empty()) {
        update->bind_null(2);
      } else {
        update->bind_text(2, result_json);
      }
      update->bind_text(3, error);
      if (status == "succeeded") {
        update->bind_double(4, 1.0);
      } else {
        update->bind_null(4);
      }
      update->bind_text(5, now);
      update->bind_text(6, now);
      update->bind_int64(7, id);
      update->run();
    }
    insert_signals(connection, SignalOwner::kJob, id, signals);
  });
}

CancelOutcome SqliteRepository::request_job_cancel(Id id) {
  return write([this, id](Connection& connection) {
    const std::optional<std::string> status = job_status(connection, id);
    if (!status) return CancelOutcome::kNotFound;
    if (is_terminal_status(*status)) return CancelOutcome::kAlreadyFinished;
    const std::string now = clock_();
    if (*status == "queued") {
      auto cancel =
          connection.prepare("UPDATE jobs SET status = 'cancelled', finished_at = ?, updated_at = ? WHERE id = ?");
      cancel->bind_text(1, now);
      cancel->bind_text(2, now);
      cancel->bind_int64(3, id);
      cancel->run();
      return CancelOutcome::kCancelled;
    }
    auto flag = connection.prepare("UPDATE jobs SET cancel_requested = 1, updated_at = ? WHERE id = ?");
    flag->bind_text(1, now);
    flag->bind_int64(2, id);
    flag->run();
    return CancelOutcome::kRequested;
  });
}

int SqliteRepository::requeue_expired_jobs(int max_attempts) {
  return write([this, max_attempts](Connection& connection) {
    // Lease time is the system clock's (as claim_next_job wrote it), not the injected clock's. A
    // NULL lease is a job left running by a build without leases: expired.
    std::vector<ExpiredJob> expired;
    {
      auto select = connection.prepare(
          "SELECT id, worker, attempts, cancel_requested FROM jobs WHERE status = 'running' AND "
          "(lease_expires_at IS NULL OR lease_expires_at <= ?) ORDER BY id");
      select->bind_text(1, format_utc_iso8601(std::chrono::system_clock::now()));
      while (select->step()) {
        expired.push_back(ExpiredJob{select->column_int64(0), select->column_text(1),
                                     static_cast<int>(select->column_int64(2)), select->column_int64(3) != 0});
      }
    }
    if (expired.empty()) return 0;
    const std::string now = clock_();
    for (const ExpiredJob& job : expired) {
      // Under the write lock nothing changed since the select: each update hits its row.
      if (job.cancel_requested) {  // the user asked for it to stop: do not run it again
        auto cancel = connection.prepare(
            "UPDATE jobs SET status = 'cancelled', message = ?, finished_at = ?, updated_at = ?, "
            "lease_expires_at = NULL WHERE id = ?");
        cancel->bind_text(1, lease_expired_cancel_message(job.worker));
        cancel->bind_text(2, now);
        cancel->bind_text(3, now);
        cancel->bind_int64(4, job.id);
        cancel->run();
      } else if (job.attempts >= max_attempts) {
        auto fail = connection.prepare(
            "UPDATE jobs SET status = 'failed', error = ?, finished_at = ?, updated_at = ?, lease_expires_at = NULL "
            "WHERE id = ?");
        fail->bind_text(1, lease_expired_failure(job.worker, job.attempts));
        fail->bind_text(2, now);
        fail->bind_text(3, now);
        fail->bind_int64(4, job.id);
        fail->run();
      } else {
        auto requeue = connection.prepare(
            "UPDATE jobs SET status = 'queued', message = ?, worker = '', started_at = NULL, lease_expires_at = NULL, "
            "progress = 0, updated_at = ? WHERE id = ?");
        requeue->bind_text(1, lease_expired_requeue_message(job.worker));
        requeue->bind_text(2, now);
        requeue->bind_int64(3, job.id);
        requeue->run();
      }
    }
    return static_cast<int>(expired.size());
  });
}

bool SqliteRepository::release_job(Id id, const std::string& worker, const std::string& message) {
  return write([this, id, &worker, &message](Connection& connection) {
    const std::string now = clock_();
    auto release = connection.prepare(
        "UPDATE jobs SET status = CASE WHEN cancel_requested <> 0 THEN 'cancelled' ELSE 'queued' END, message = ?, "
        "worker = '', started_at = NULL, lease_expires_at = NULL, progress = 0, attempts = max(attempts - 1, 0), "
        "finished_at = CASE WHEN cancel_requested <> 0 THEN ? ELSE NULL END, updated_at = ? "
        "WHERE id = ? AND status = 'running' AND worker = ?");
    release->bind_text(1, message);
    release->bind_text(2, now);
    release->bind_text(3, now);
    release->bind_int64(4, id);
    release->bind_text(5, worker);
    release->run();
    return connection.changes() == 1;
  });
}

std::vector<std::string> SqliteRepository::list_job_signal_names(Id job_id) {
  return read([job_id](Connection& connection) { return load_signal_names(connection, SignalOwner::kJob, job_id); });
}

std::optional<Signal> SqliteRepository::get_job_signal(Id job_id, const std::string& name) {
  return read([job_id, &name](Connection& connection) {
    return load_signal(connection, SignalOwner::kJob, job_id, name);
  });
}

}  // namespace fftune::storage::sqlite
