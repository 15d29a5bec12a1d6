// PostgresRepository: the job queue and the jobs' result signals.
//
// Claim protocol (docs/storage.md "Job queue", "PostgreSQL backend"): the claim is one UPDATE whose
// subquery picks the oldest queued job with FOR UPDATE SKIP LOCKED. A job another transaction is
// claiming at that moment is locked, so it is skipped rather than waited for, and READ COMMITTED
// rechecks "status = 'queued'" on a row that changed meanwhile: no two claimers, on any host, get
// one job, and none waits on another. The lease is the server's clock_timestamp() + lease, so the
// daemons' own clocks do not matter. Every other write of a worker locks the job row (FOR UPDATE)
// and checks "running under this worker" before it writes.
#include <cmath>

#include "storage/postgresql/pg_signal_table.h"

namespace fftune::storage::postgresql {

namespace {

const std::string& job_columns() {
  static const std::string columns =
      "id, kind, params_json, axis_id, status, progress, message, error, result_json, cancel_requested, worker, "
      "attempts, created_at, created_by, started_at, finished_at, updated_at, " +
      iso8601_utc("lease_expires_at");
  return columns;
}

// lease_expires_at for a lease of $N milliseconds from now, on the server's clock.
std::string lease_from_now(int parameter) {
  return "clock_timestamp() + $" + std::to_string(parameter) + "::bigint * interval '1 millisecond'";
}

JobRecord read_job(const pqxx::row& row) {
  JobRecord job;
  job.id = int8(row[0]);
  job.kind = text(row[1]);
  job.params_json = text(row[2]);
  job.axis_id = optional_int8(row[3]);
  job.status = text(row[4]);
  job.progress = float8(row[5]);
  job.message = text(row[6]);
  job.error = text(row[7]);
  job.result_json = text(row[8]);
  job.cancel_requested = boolean(row[9]);
  job.worker = text(row[10]);
  job.attempts = static_cast<int>(int8(row[11]));
  job.stamp.created_at = text(row[12]);
  job.stamp.created_by = text(row[13]);
  job.started_at = text(row[14]);   // NULL until claimed → ""
  job.finished_at = text(row[15]);  // NULL until terminal → ""
  job.updated_at = text(row[16]);
  job.lease_expires_at = text(row[17]);  // NULL unless running → ""
  return job;
}

/// Who holds a job, read with the row locked FOR UPDATE until the transaction ends.
struct JobHolder {
  std::string status;
  std::string worker;
  bool cancel_requested = false;
};

std::optional<JobHolder> lock_job(Transaction& transaction, Id id) {
  const pqxx::result rows =
      transaction.exec_params("SELECT status, worker, cancel_requested FROM jobs WHERE id = $1 FOR UPDATE", id);
  if (rows.empty()) return std::nullopt;
  return JobHolder{text(rows[0][0]), text(rows[0][1]), boolean(rows[0][2])};
}

}  // namespace

std::optional<JobRecord> find_job(Transaction& transaction, Id id) {
  const pqxx::result rows = transaction.exec_params("SELECT " + job_columns() + " FROM jobs WHERE id = $1", id);
  if (rows.empty()) return std::nullopt;
  return read_job(rows[0]);
}

JobRecord PostgresRepository::create_job(const NewJob& job) {
  JobRecord record;
  record.kind = job.kind;
  record.params_json = job.params_json;
  record.axis_id = job.axis_id;
  record.status = "queued";
  record.result_json = "{}";
  record.id = write("create job", [this, &record, &job](Transaction& transaction) {
    if (job.axis_id) require_row(transaction, "axes", "axis", *job.axis_id, "job");
    record.stamp = Stamp{clock_(), job.created_by};
    record.updated_at = record.stamp.created_at;
    return returned_id(transaction.exec_params(
        "INSERT INTO jobs (kind, params_json, axis_id, status, created_at, created_by, updated_at) "
        "VALUES ($1, $2, $3, 'queued', $4, $5, $6) RETURNING id",
        record.kind, record.params_json, nullable_int8(record.axis_id), record.stamp.created_at,
        record.stamp.created_by, record.updated_at));
  });
  return record;
}

std::optional<JobRecord> PostgresRepository::get_job(Id id) {
  return read("get job", [id](Transaction& transaction) { return find_job(transaction, id); });
}

std::optional<std::string> PostgresRepository::get_job_status(Id id) {
  return read("get job status", [id](Transaction& transaction) -> std::optional<std::string> {
    const pqxx::result rows = transaction.exec_params("SELECT status FROM jobs WHERE id = $1", id);
    if (rows.empty()) return std::nullopt;
    return rows[0][0].as<std::string>();
  });
}

Page<JobRecord> PostgresRepository::list_jobs(const JobQuery& query) {
  Filter filter;
  if (query.kind) filter.equals("kind", *query.kind);
  if (query.status) filter.equals("status", *query.status);
  if (query.axis_id) filter.equals("axis_id", *query.axis_id);
  add_stamp_filter(filter, query.stamp);
  return read("list jobs", [&](Transaction& transaction) {
    return list_page<JobRecord>(transaction, "jobs", job_columns().c_str(), filter, query.limit, query.offset,
                                read_job);
  });
}

std::optional<JobRecord> PostgresRepository::claim_next_job(const std::string& worker,
                                                            std::chrono::milliseconds lease) {
  require_positive_lease(lease.count(), "claim_next_job");
  return write("claim a job", [this, &worker, lease](Transaction& transaction) -> std::optional<JobRecord> {
    const std::string now = clock_();
    const pqxx::result claimed = transaction.exec_params(
        "UPDATE jobs SET status = 'running', worker = $1, started_at = $2, updated_at = $2, lease_expires_at = " +
            lease_from_now(3) +
            ", attempts = attempts + 1, progress = 0, message = '' WHERE id = (SELECT id FROM jobs WHERE status = "
            "'queued' ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED) AND status = 'queued' RETURNING " +
            job_columns(),
        worker, now, static_cast<std::int64_t>(lease.count()));
    if (claimed.empty()) return std::nullopt;
    return read_job(claimed[0]);
  });
}

bool PostgresRepository::renew_job_lease(Id id, const std::string& worker, std::chrono::milliseconds lease) {
  require_positive_lease(lease.count(), "renew_job_lease");
  return write("renew a job lease", [id, &worker, lease](Transaction& transaction) {
    const pqxx::result renewed = transaction.exec_params(
        "UPDATE jobs SET lease_expires_at = " + lease_from_now(1) +
            " WHERE id = $2 AND status = 'running' AND worker = $3",
        static_cast<std::int64_t>(lease.count()), id, worker);
    return renewed.affected_rows() == 1;
  });
}

bool PostgresRepository::update_job_progress(Id id, const std::string& worker, double progress,
                                             const std::string& message) {
  return write("update job progress", [this, id, &worker, progress, &message](Transaction& transaction) {
    const std::optional<JobHolder> holder = lock_job(transaction, id);
    if (!holder || holder->status != "running" || holder->worker != worker) return true;  // not its job: stop
    // NaN keeps the stored progress (NULL → coalesce).
    const Nullable value =
        std::isnan(progress) ? Nullable() : Nullable(float8_text(std::clamp(progress, 0.0, 1.0)));
    transaction.exec_params(
        "UPDATE jobs SET progress = coalesce($1::double precision, progress), message = $2, updated_at = $3 "
        "WHERE id = $4",
        value, message, clock_(), id);
    return holder->cancel_requested;
  });
}

void PostgresRepository::finish_job(Id id, const std::string& worker, const std::string& status,
                                    const std::string& result_json, const std::string& error,
                                    const std::vector<NamedSignal>& signals) {
  require_terminal_status(status);
  require_unique_names(signals);
  write("finish job", [this, id, &worker, &status, &result_json, &error, &signals](Transaction& transaction) {
    const std::optional<JobHolder> holder = lock_job(transaction, id);
    if (!holder) throw StorageError(StorageError::Kind::kConflict, missing_job_message(id));
    if (holder->status != "running") {
      throw StorageError(StorageError::Kind::kConflict, job_not_running_message(id, holder->status, worker));
    }
    if (holder->worker != worker) {
      throw StorageError(StorageError::Kind::kConflict, job_held_by_other_message(id, holder->worker, worker));
    }
    const std::string now = clock_();
    transaction.exec_params(
        "UPDATE jobs SET status = $1, result_json = coalesce($2, result_json), error = $3, "
        "progress = coalesce($4::double precision, progress), finished_at = $5, updated_at = $5, "
        "lease_expires_at = NULL WHERE id = $6",
        status, nullable_text(result_json), error, status == "succeeded" ? Nullable("1") : Nullable(), now, id);
    insert_signals(transaction, SignalOwner::kJob, id, signals);
  });
}

CancelOutcome PostgresRepository::request_job_cancel(Id id) {
  return write("cancel job", [this, id](Transaction& transaction) {
    const std::optional<JobHolder> holder = lock_job(transaction, id);
    if (!holder) return CancelOutcome::kNotFound;
    if (is_terminal_status(holder->status)) return CancelOutcome::kAlreadyFinished;
    const std::string now = clock_();
    if (holder->status == "queued") {
      transaction.exec_params("UPDATE jobs SET status = 'cancelled', finished_at = $1, updated_at = $1 WHERE id = $2",
                              now, id);
      return CancelOutcome::kCancelled;
    }
    transaction.exec_params("UPDATE jobs SET cancel_requested = true, updated_at = $1 WHERE id = $2", now, id);
    return CancelOutcome::kRequested;
  });
}

bool PostgresRepository::release_job(Id id, const std::string& worker, const std::string& message) {
  return write("release a job", [this, id, &worker, &message](Transaction& transaction) {
    const std::string now = clock_();
    const pqxx::result released = transaction.exec_params(
        "UPDATE jobs SET status = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END, message = $1, "
        "worker = '', started_at = NULL, lease_expires_at = NULL, progress = 0, attempts = greatest(attempts - 1, 0), "
        "finished_at = CASE WHEN cancel_requested THEN $2 ELSE NULL END, updated_at = $2 "
        "WHERE id = $3 AND status = 'running' AND worker = $4",
        message, now, id, worker);
    return released.affected_rows() == 1;
  });
}

int PostgresRepository::requeue_expired_jobs(int max_attempts) {
  return write("requeue expired jobs", [this, max_attempts](Transaction& transaction) {
    // SKIP LOCKED: a job whose worker is renewing or finishing it right now, or that another
    // daemon's requeue_expired_jobs is taking back, is left to them. A NULL lease is a job left
    // running by a build without leases: expired.
    const pqxx::result expired = transaction.exec(
        "SELECT id, worker, attempts, cancel_requested FROM jobs WHERE status = 'running' AND "
        "(lease_expires_at IS NULL OR lease_expires_at <= clock_timestamp()) ORDER BY id FOR UPDATE SKIP LOCKED");
    if (expired.empty()) return 0;
    const std::string now = clock_();
    for (const pqxx::row& row : expired) {
      const Id id = int8(row[0]);
      const std::string worker = text(row[1]);
      const int attempts = static_cast<int>(int8(row[2]));
      if (boolean(row[3])) {  // the user asked for it to stop: do not run it again
        transaction.exec_params(
            "UPDATE jobs SET status = 'cancelled', message = $1, finished_at = $2, updated_at = $2, "
            "lease_expires_at = NULL WHERE id = $3",
            lease_expired_cancel_message(worker), now, id);
      } else if (attempts >= max_attempts) {
        transaction.exec_params(
            "UPDATE jobs SET status = 'failed', error = $1, finished_at = $2, updated_at = $2, "
            "lease_expires_at = NULL WHERE id = $3",
            lease_expired_failure(worker, attempts), now, id);
      } else {
        transaction.exec_params(
            "UPDATE jobs SET status = 'queued', message = $1, worker = '', started_at = NULL, "
            "lease_expires_at = NULL, progress = 0, updated_at = $2 WHERE id = $3",
            lease_expired_requeue_message(worker), now, id);
      }
    }
    return static_cast<int>(expired.size());
  });
}

std::vector<std::string> PostgresRepository::list_job_signal_names(Id job_id) {
  return read("list job signals", [job_id](Transaction& transaction) {
    return load_signal_names(transaction, SignalOwner::kJob, job_id);
  });
}

std::optional<Signal> PostgresRepository::get_job_signal(Id job_id, const std::string& name) {
  return read("get job signal", [job_id, &name](Transaction& transaction) {
    return load_signal(transaction, SignalOwner::kJob, job_id, name);
  });
}

}  // namespace fftune::storage::postgresql
