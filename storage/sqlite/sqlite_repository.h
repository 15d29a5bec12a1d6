#pragma once
/// @file
/// The SQLite backend of the Repository (the default storage, URL "sqlite:PATH"). The schema, the
/// blob format and the migration procedure are in docs/storage.md.
///
/// Concurrency model:
///  - a ConnectionPool (connection_pool.h) gives each calling thread a sqlite3* connection of its
///    own for the duration of one method (a mutex-protected free list; new connections are opened
///    on demand up to SqliteOptions::max_connections, then callers wait for a returned one);
///  - the database runs in WAL mode, so reads (each in one read transaction: a list's page and
///    its total come from the same snapshot) run concurrently with each other and with a write;
///  - every write is one BEGIN IMMEDIATE … COMMIT transaction, rolled back on any exception.
///    Writers of this process queue on a mutex before BEGIN IMMEDIATE (so they do not spin in
///    SQLite's busy handler against each other); writers of other processes (`fftuned migrate`,
///    `fftuned token create`) are waited for up to the busy timeout, then kUnavailable.
/// Every public method is thread-safe. The destructor must not run concurrently with any of them.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "storage/repository.h"
#include "storage/clock.h"

namespace fftune::storage::sqlite {

class Connection;
class ConnectionPool;

/// Settings of a SqliteRepository; the defaults are what open_repository() uses.
struct SqliteOptions {
  /// Source of created_at / updated_at; empty means system_clock_utc_iso8601. Must be thread-safe.
  Clock clock;
  /// Upper bound of open connections (≥ 1); one per concurrently calling thread is ideal.
  int max_connections = 16;
  /// How long to wait for a lock (another process's write) or a free connection → kUnavailable.
  std::chrono::milliseconds busy_timeout{5000};
};

/// A Repository on one SQLite database file.
class SqliteRepository final : public Repository {
 public:
  /// Opens (creating it and its parent directories) the database at path, switches it to WAL and
  /// applies the pending migrations (migrations.h).
  /// @throws std::invalid_argument for an empty path, ":memory:" or max_connections < 1;
  ///         StorageError(kUnavailable) if it cannot be opened or its schema is newer than this
  ///         build knows; StorageError(kCorrupt) if the file is not an SQLite database.
  explicit SqliteRepository(std::string path, SqliteOptions options = {});
  /// Checkpoints the WAL into the database file (PRAGMA wal_checkpoint(TRUNCATE), best effort),
  /// then finalizes every statement and closes every connection.
  ~SqliteRepository() override;
  SqliteRepository(const SqliteRepository&) = delete;
  SqliteRepository& operator=(const SqliteRepository&) = delete;

  /// The database file's path as given.
  const std::string& path() const noexcept { return path_; }

  std::string backend() const override { return "sqlite"; }
  int schema_version() override;

  /// Stamps created_at = updated_at = clock().
  AxisRecord create_axis(const NewAxis& axis) override;
  std::optional<AxisRecord> get_axis(Id id) override;
  /// Filters name and preset are exact matches. limit is clamped to 1 … 1000, offset to ≥ 0.
  Page<AxisRecord> list_axes(const AxisQuery& query) override;
  /// Sets updated_at = clock() when at least one field is set; an update with no field set
  /// returns the record unchanged and writes nothing.
  std::optional<AxisRecord> update_axis(Id id, const AxisUpdate& update) override;
  /// Dependents are the axis's trials, ILC sessions, jobs (whatever their status), controllers and
  /// tuning sessions. With cascade, deletes in one transaction the controllers (their signals and
  /// evaluations go by ON DELETE CASCADE), then the ILC sessions (their iterations and signals
  /// likewise), then the tuning sessions (their tasks likewise), then the jobs (their signals
  /// likewise), then the trials (and their signals), then the axis: the sessions' iterations and
  /// tasks reference the trials, so they must go first. Controllers and
  /// evaluations of other axes that point at a deleted job or trial keep their row with job_id /
  /// trial_id NULL. A worker still running a deleted job finds out at its next update_job_progress
  /// (true: stop) or finish_job (kConflict).
  DeleteOutcome delete_axis(Id id, bool cascade) override;

  /// The record's length and channels are those of its signals (0 and 0 without signals).
  /// @throws fftune::InvalidArgument("signals") if the signals differ in length or channel count,
  ///         or two share a name.
  ReferenceRecord create_reference(const NewReference& reference) override;
  std::optional<ReferenceRecord> get_reference(Id id, bool with_signals) override;
  /// Filter kind is an exact match; limit and offset as list_axes.
  Page<ReferenceRecord> list_references(const ReferenceQuery& query) override;

  /// @throws StorageError(kConflict) naming the missing id if the axis or the reference does not
  ///         exist (nothing is written); fftune::InvalidArgument("signals") if a signal's length
  ///         differs from trial.length or two signals share a name.
  TrialRecord create_trial(const NewTrial& trial) override;
  std::optional<TrialRecord> get_trial(Id id, bool with_signals) override;
  /// Filters axis_id, reference_id and source are exact matches; limit and offset as list_axes.
  Page<TrialRecord> list_trials(const TrialQuery& query) override;

  /// Stores the session at iteration 0 with status_reason "" and initial_signal as ILC signal 0,
  /// stamped created_at = updated_at = clock().
  /// @throws StorageError(kConflict) naming the missing id if the axis or the reference does not
  ///         exist (nothing is written).
  IlcSessionRecord create_ilc_session(const NewIlcSession& session) override;
  std::optional<IlcSessionRecord> get_ilc_session(Id id) override;
  /// Filters axis_id and status are exact matches; limit and offset as list_axes.
  Page<IlcSessionRecord> list_ilc_sessions(const IlcSessionQuery& query) override;
  /// In one write transaction: checks the session (kConflict "ILC session N does not exist";
  /// kConflict "ILC session N is at iteration M, not K" unless its iteration is
  /// step.expected_iteration), stores step.trial exactly as create_trial does, the iteration row
  /// (expected_iteration, the trial's id, step.metrics_json), ILC signal expected_iteration + 1 if
  /// step.next_signal is set, and sets the session's iteration to expected_iteration + 1 with
  /// step.status, step.status_reason and updated_at. Any failure writes nothing.
  /// @throws fftune::InvalidArgument as create_trial; ("trial.axis_id") if the trial is not on the
  ///         session's axis; StorageError(kConflict) as create_trial for a missing reference.
  Id record_ilc_step(Id session_id, const IlcStep& step) override;
  /// Sets status, status_reason and updated_at.
  bool set_ilc_session_status(Id session_id, const std::string& status, const std::string& reason) override;
  /// Empty for a missing session.
  std::vector<IlcIterationRecord> list_ilc_iterations(Id session_id) override;
  std::optional<Signal> get_ilc_signal(Id session_id, int iteration) override;

  /// status "queued", progress 0, result_json "{}", attempts 0, created_at = updated_at = clock().
  /// @throws StorageError(kConflict) naming the id if job.axis_id is set and the axis is missing.
  JobRecord create_job(const NewJob& job) override;
  std::optional<JobRecord> get_job(Id id) override;
  std::optional<std::string> get_job_status(Id id) override;
  /// Filters kind, status and axis_id are exact matches; limit and offset as list_axes.
  Page<JobRecord> list_jobs(const JobQuery& query) override;
  /// In one BEGIN IMMEDIATE transaction (so neither another thread nor another process on the same
  /// file can claim the same job): takes the queued job with the lowest id and sets status
  /// "running", worker, started_at = updated_at = clock(), lease_expires_at = the system clock +
  /// lease, attempts + 1, progress 0, message "".
  /// @return the claimed job as stored, or nullopt if none is queued.
  /// @throws std::invalid_argument if lease ≤ 0.
  std::optional<JobRecord> claim_next_job(const std::string& worker, std::chrono::milliseconds lease) override;
  /// Sets lease_expires_at = the system clock + lease if the job is running under worker (updated_at
  /// is not touched: a renewal is not a change a client sees).
  /// @return false otherwise. @throws std::invalid_argument if lease ≤ 0.
  bool renew_job_lease(Id id, const std::string& worker, std::chrono::milliseconds lease) override;
  /// Stores progress (clamped to 0 … 1; NaN keeps the stored value), message and updated_at of a
  /// job running under worker. Any other job (not running, another worker's, missing) is left as
  /// it is.
  /// @return cancel_requested for a job running under worker; true for any other (so that its
  ///         worker stops).
  bool update_job_progress(Id id, const std::string& worker, double progress, const std::string& message) override;
  /// Finishes a job running under worker: status, result_json (kept "{}" if empty), error,
  /// finished_at = updated_at = clock(), progress 1 on "succeeded", lease cleared, and the signals
  /// in job_signals, all in one transaction.
  /// @throws std::invalid_argument unless status is "succeeded", "failed" or "cancelled";
  ///         fftune::InvalidArgument("signals") if two signals share a name;
  ///         StorageError(kConflict) if the job does not exist, is not running ("job N is queued,
  ///         not running …") or runs under another worker ("job N is running under W2, not W1 …");
  ///         nothing is written then.
  void finish_job(Id id, const std::string& worker, const std::string& status, const std::string& result_json,
                  const std::string& error, const std::vector<NamedSignal>& signals) override;
  /// queued → cancelled (finished_at set): kCancelled; running → cancel_requested: kRequested;
  /// succeeded/failed/cancelled: kAlreadyFinished; missing: kNotFound.
  CancelOutcome request_job_cancel(Id id) override;
  /// Every running job whose lease_expires_at ≤ the system clock (or is NULL: left running by a
  /// build without leases): if cancellation was requested, cancelled; else if attempts ≥
  /// max_attempts, failed with error "lease of worker W expired after N attempts"; else queued
  /// again (worker, started_at, lease and progress cleared, message "re-queued: the lease of
  /// worker W expired"). One transaction. @return the number of jobs changed.
  int requeue_expired_jobs(int max_attempts) override;
  bool release_job(Id id, const std::string& worker, const std::string& message) override;
  std::vector<std::string> list_job_signal_names(Id job_id) override;
  std::optional<Signal> get_job_signal(Id job_id, const std::string& name) override;

  /// Stores the controller with evaluated_rms unset, evaluation_count 0, created_at = clock(),
  /// and its signals (in order, bit-exact), in one transaction.
  /// @throws fftune::InvalidArgument("sample_time_s") unless it is finite and > 0;
  ///         ("fit_error") if it is set and NaN or negative; ("signals") if two signals share a name;
  ///         StorageError(kConflict) naming the id if the axis, or the job when set, does not exist.
  ///         Nothing is written then.
  ControllerRecord create_controller(const NewController& controller) override;
  std::optional<ControllerRecord> get_controller(Id id) override;
  /// Filters axis_id, kind and job_id are exact matches; limit and offset as list_axes. Ordered by
  /// query.order: id descending; or fit_error / evaluated_rms ascending with the controllers that
  /// have none last, ties (and the ones without) by id descending.
  Page<ControllerRecord> list_controllers(const ControllerQuery& query) override;
  /// Empty for a missing controller.
  std::vector<std::string> list_controller_signal_names(Id controller_id) override;
  std::optional<Signal> get_controller_signal(Id controller_id, const std::string& name) override;
  /// In one transaction: stores the evaluation (created_at = clock()) and sets the controller's
  /// evaluated_rms = evaluation.rms and evaluation_count + 1.
  /// @throws fftune::InvalidArgument("rms") / ("max_abs") if NaN or negative (+inf, a diverged run,
  ///         is stored); StorageError(kConflict) naming the id if the controller, the reference, or
  ///         the trial / job when set, does not exist. Nothing is written then.
  ControllerEvaluationRecord add_controller_evaluation(const NewControllerEvaluation& evaluation) override;
  /// Oldest first (by id); empty for a missing controller.
  std::vector<ControllerEvaluationRecord> list_controller_evaluations(Id controller_id) override;
  std::vector<ControllerEvaluationRecord> list_axis_evaluations(Id axis_id, int limit) override;

  /// Stores the session at iteration 0 with status_reason "", stamped created_at = updated_at =
  /// clock().
  /// @throws fftune::InvalidArgument("method") unless it is "iv", "basis" or "mdi"; ("stage") unless
  ///         it is "sim" or "lab"; StorageError(kConflict) naming the id if the axis does not exist.
  ///         Nothing is written then.
  TuningSessionRecord create_tuning_session(const NewTuningSession& session) override;
  std::optional<TuningSessionRecord> get_tuning_session(Id id) override;
  /// Filters axis_id and status are exact matches; limit and offset as list_axes.
  Page<TuningSessionRecord> list_tuning_sessions(const TuningSessionQuery& query) override;
  /// Before the transaction, the trial's own checks (as create_trial; "trial.reference_id" if it
  /// has none). Then in one write transaction: checks the session (kConflict "tuning session N does
  /// not exist"; kConflict "tuning session N is at iteration M, not K" unless its iteration is
  /// step.expected_iteration; fftune::InvalidArgument("trial.axis_id") if the trial is not on the
  /// session's axis), stores step.trial exactly as create_trial does (kConflict naming a missing
  /// reference), the task row (expected_iteration, the trial's reference and id,
  /// step.task_theta_json, step.metrics_json), and sets the session's theta_json =
  /// step.next_theta_json, iteration = expected_iteration + 1, step.status, step.status_reason and
  /// updated_at. One timestamp stamps the trial, the task and the session. Any failure writes
  /// nothing.
  /// @throws fftune::InvalidArgument as create_trial; ("trial.reference_id"); ("trial.axis_id");
  ///         StorageError(kConflict) as above.
  Id record_tuning_step(Id session_id, const TuningStep& step) override;
  /// Sets status, status_reason and updated_at.
  bool set_tuning_session_status(Id session_id, const std::string& status, const std::string& reason) override;
  /// Empty for a missing session.
  std::vector<TuningTaskRecord> list_tuning_tasks(Id session_id) override;

  /// One read transaction (one snapshot of the file).
  std::optional<AxisHistory> export_axis(Id axis_id) override;
  /// One BEGIN IMMEDIATE transaction. Rows inserted with their own id raise the AUTOINCREMENT
  /// counter (sqlite_sequence) to at least that id, so later creates get fresh ids.
  ImportOutcome import_history(const AxisHistory& history) override;

  /// Stores the token with created_at = clock(); expires_at "" is stored as NULL.
  /// @throws fftune::InvalidArgument("key_id" / "user" / "salt_hex" / "hash_hex") if empty;
  ///         StorageError(kConflict) "token key_id "K" already exists" (nothing written).
  TokenRecord create_token(const NewToken& token) override;
  std::optional<TokenRecord> get_token(const std::string& key_id) override;
  /// Ascending by id.
  std::vector<TokenRecord> list_tokens() override;
  /// revoked_at = coalesce(revoked_at, clock()).
  bool revoke_token(const std::string& key_id) override;

 private:
  /// Runs body(connection) in a write transaction on a borrowed connection; commits if it
  /// returns, rolls back if it throws.
  template <typename Body>
  auto write(Body&& body);
  /// Runs body(connection) in a read transaction on a borrowed connection.
  template <typename Body>
  auto read(Body&& body);

  std::string path_;
  Clock clock_;
  std::unique_ptr<ConnectionPool> pool_;
  std::mutex write_mutex_;  // serializes this process's write transactions
};

}  // namespace fftune::storage::sqlite
