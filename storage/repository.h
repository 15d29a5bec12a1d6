#pragma once
/// @file
/// The storage interface. The server and the job runner use only this; backends (SQLite,
/// PostgreSQL) implement it, so neither server/ nor core/ changes when one is added.
///
/// Semantics every backend keeps:
///  - every write is one transaction: it happens whole or not at all;
///  - not-found is a value (std::nullopt / DeleteOutcome::kNotFound), distinct from failure;
///  - failures throw StorageError with a kind the server maps to an HTTP status;
///  - lists are newest first (by id, descending) with limit/offset and the total count;
///  - signals are read back bit-exact;
///  - caller mistakes inside a record (a trial's signal whose length differs from the trial's,
///    two signals with one name, reference signals of differing length or channel count) throw
///    fftune::InvalidArgument naming the field ("signals.y"), like the core does.
/// Thread-safety: every method may be called concurrently from several threads.

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "storage/history.h"
#include "storage/records.h"

namespace fftune::storage {

/// A storage failure (not a not-found).
class StorageError : public std::runtime_error {
 public:
  enum class Kind {
    kUnavailable,  ///< the database cannot be reached or is locked past the timeout (→ 503)
    kConflict,     ///< a constraint forbids the write (e.g. a referenced record is missing) (→ 409)
    kFull,         ///< the disk or database is full (→ 507)
    kCorrupt,      ///< stored data does not decode (→ 500)
    kInternal,     ///< anything else (→ 500)
  };
  StorageError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

enum class DeleteOutcome {
  kDeleted,
  kNotFound,
  kHasDependents,  ///< the record still has dependents and cascade was not asked for
};

class Repository {
 public:
  virtual ~Repository() = default;

  /// "sqlite" or "postgresql".
  virtual std::string backend() const = 0;
  /// Current schema version (the number of applied migrations).
  virtual int schema_version() = 0;

  // Axes.
  virtual AxisRecord create_axis(const NewAxis& axis) = 0;
  virtual std::optional<AxisRecord> get_axis(Id id) = 0;
  virtual Page<AxisRecord> list_axes(const AxisQuery& query) = 0;
  /// @return the updated record, or nullopt if there is no such axis.
  virtual std::optional<AxisRecord> update_axis(Id id, const AxisUpdate& update) = 0;
  /// Deletes the axis; with cascade, also its trials, ILC sessions (with their iterations and
  /// signals), jobs (with their signals), controllers (with their signals and evaluations) and
  /// tuning sessions (with their tasks); without, refuses while it has any (kHasDependents).
  virtual DeleteOutcome delete_axis(Id id, bool cascade) = 0;

  // References.
  virtual ReferenceRecord create_reference(const NewReference& reference) = 0;
  virtual std::optional<ReferenceRecord> get_reference(Id id, bool with_signals) = 0;
  virtual Page<ReferenceRecord> list_references(const ReferenceQuery& query) = 0;

  // Trials. create_trial throws StorageError(kConflict) if the axis or the reference is missing.
  virtual TrialRecord create_trial(const NewTrial& trial) = 0;
  virtual std::optional<TrialRecord> get_trial(Id id, bool with_signals) = 0;
  virtual Page<TrialRecord> list_trials(const TrialQuery& query) = 0;

  // ILC sessions. create_ilc_session throws StorageError(kConflict) if the axis or the reference
  // is missing. record_ilc_step writes the trial, the iteration, the next signal and the new
  // status atomically; it throws StorageError(kConflict) if the session's iteration is not
  // step.expected_iteration (another step got there first) — nothing is written then.
  virtual IlcSessionRecord create_ilc_session(const NewIlcSession& session) = 0;
  virtual std::optional<IlcSessionRecord> get_ilc_session(Id id) = 0;
  virtual Page<IlcSessionRecord> list_ilc_sessions(const IlcSessionQuery& query) = 0;
  /// @return the stored trial's id.
  virtual Id record_ilc_step(Id session_id, const IlcStep& step) = 0;
  /// @return false if there is no such session.
  virtual bool set_ilc_session_status(Id session_id, const std::string& status, const std::string& reason) = 0;
  /// Iterations in ascending order.
  virtual std::vector<IlcIterationRecord> list_ilc_iterations(Id session_id) = 0;
  /// The ILC signal of an iteration (0 … iteration), or nullopt.
  virtual std::optional<Signal> get_ilc_signal(Id session_id, int iteration) = 0;

  // Jobs. The queue: create_job → status queued; claim_next_job hands the oldest queued job to
  // one worker (atomically: never to two, even across daemons sharing the database), status
  // running, attempts + 1, under a lease that the worker renews while it runs
  // (renew_job_lease). update_job_progress and finish_job take the worker's name and refuse a job
  // that is no longer running under it. requeue_expired_jobs, called by any daemon at any time,
  // takes back the jobs whose lease ran out (their worker died or hangs): queued again, or failed
  // once they were claimed max_attempts times.
  //
  // Lease time is real wall-clock time, independent of the repository's injected Clock (which
  // stamps created_at / updated_at / started_at): SQLite uses the process's system clock,
  // PostgreSQL the database server's clock_timestamp(), so that daemons on several hosts agree.
  virtual JobRecord create_job(const NewJob& job) = 0;
  virtual std::optional<JobRecord> get_job(Id id) = 0;
  /// The job's status alone, without its parameters or result (a long poll's cheap read between
  /// full ones), or nullopt if there is no such job.
  virtual std::optional<std::string> get_job_status(Id id) = 0;
  virtual Page<JobRecord> list_jobs(const JobQuery& query) = 0;
  /// Claims the oldest queued job for worker: status running, worker, attempts + 1, started_at,
  /// lease_expires_at = now + lease. Atomic: no two callers (threads, processes, hosts) get one job.
  /// @return the claimed job as stored, or nullopt if none is queued.
  /// @throws std::invalid_argument if lease ≤ 0.
  virtual std::optional<JobRecord> claim_next_job(const std::string& worker, std::chrono::milliseconds lease) = 0;
  /// Extends the lease of a job running under worker to now + lease. A lease that ran out but was
  /// not yet taken back by requeue_expired_jobs is extended as well (nobody else holds the job).
  /// @return false if the job is not running under worker (re-queued after its lease expired and
  ///         maybe claimed by another, finished, deleted): the worker must stop without finishing.
  /// @throws std::invalid_argument if lease ≤ 0.
  virtual bool renew_job_lease(Id id, const std::string& worker, std::chrono::milliseconds lease) = 0;
  /// Stores progress and message of a job running under worker.
  /// @return true if the worker should stop: cancellation was requested, or the job is not running
  ///         under worker (then nothing is written).
  virtual bool update_job_progress(Id id, const std::string& worker, double progress, const std::string& message) = 0;
  /// Sets a terminal status (with the result, or the error) and stores the result signals, of a job
  /// running under worker; its lease ends.
  /// @throws StorageError(kConflict) if the job does not exist or is not running under worker (the
  ///         message says whose it is now, or that it is not running); nothing is written then.
  virtual void finish_job(Id id, const std::string& worker, const std::string& status, const std::string& result_json,
                          const std::string& error, const std::vector<NamedSignal>& signals) = 0;
  virtual CancelOutcome request_job_cancel(Id id) = 0;
  /// Takes back every running job whose lease has expired, in one transaction: cancelled if
  /// cancellation had been requested, else failed (the error names the worker and that its lease
  /// expired) once attempts ≥ max_attempts, else queued again. Safe to call from every daemon at
  /// any time.
  /// @return the number of jobs changed.
  virtual int requeue_expired_jobs(int max_attempts) = 0;
  /// Hands a job running under worker back to the queue at once, as a daemon that is shutting
  /// down does with the jobs it cut short: queued (cancelled if cancellation was requested), its
  /// worker, lease, start and progress cleared, and the interrupted attempt not counted
  /// (attempts − 1), with `message` saying why.
  /// @return false if the job is not running under worker (nothing changed).
  virtual bool release_job(Id id, const std::string& worker, const std::string& message) = 0;
  /// The names of a job's result signals, in insertion order.
  virtual std::vector<std::string> list_job_signal_names(Id job_id) = 0;
  virtual std::optional<Signal> get_job_signal(Id job_id, const std::string& name) = 0;

  // Controllers. create_controller throws StorageError(kConflict) if the axis (or the job, when
  // given) is missing; fftune::InvalidArgument("signals") for two signals with one name.
  // add_controller_evaluation throws StorageError(kConflict) if the controller, the reference,
  // or the trial/job when given, is missing; it also updates the controller's evaluated_rms.
  virtual ControllerRecord create_controller(const NewController& controller) = 0;
  virtual std::optional<ControllerRecord> get_controller(Id id) = 0;
  virtual Page<ControllerRecord> list_controllers(const ControllerQuery& query) = 0;
  /// The names of a controller's signals, in insertion order.
  virtual std::vector<std::string> list_controller_signal_names(Id controller_id) = 0;
  virtual std::optional<Signal> get_controller_signal(Id controller_id, const std::string& name) = 0;
  virtual ControllerEvaluationRecord add_controller_evaluation(const NewControllerEvaluation& evaluation) = 0;
  /// Oldest first.
  virtual std::vector<ControllerEvaluationRecord> list_controller_evaluations(Id controller_id) = 0;
  /// The evaluations of every controller of an axis, oldest first: the newest `limit` (1 … 10000)
  /// of them. An unknown axis has none.
  virtual std::vector<ControllerEvaluationRecord> list_axis_evaluations(Id axis_id, int limit) = 0;

  // Tuning sessions. create_tuning_session throws StorageError(kConflict) if the axis is missing.
  // record_tuning_step writes the trial, the task row, the session's next θ, iteration + 1 and
  // status atomically; it throws StorageError(kConflict) if the session's iteration is not
  // step.expected_iteration (another step got there first), if the session or the trial's
  // reference is missing — nothing is written then — and fftune::InvalidArgument("trial.axis_id")
  // for a trial on another axis, ("trial.reference_id") for a trial without a reference.
  virtual TuningSessionRecord create_tuning_session(const NewTuningSession& session) = 0;
  virtual std::optional<TuningSessionRecord> get_tuning_session(Id id) = 0;
  virtual Page<TuningSessionRecord> list_tuning_sessions(const TuningSessionQuery& query) = 0;
  /// @return the stored trial's id.
  virtual Id record_tuning_step(Id session_id, const TuningStep& step) = 0;
  /// @return false if there is no such session.
  virtual bool set_tuning_session_status(Id session_id, const std::string& status, const std::string& reason) = 0;
  /// Tasks in ascending order of iteration.
  virtual std::vector<TuningTaskRecord> list_tuning_tasks(Id session_id) = 0;

  // Export and import of an axis's history (storage/history.h, docs/export-format.md).
  /// Reads the axis and everything that hangs off it in one read transaction (one consistent
  /// snapshot), every list ascending by id, signals included. A weak link (a controller's job, an
  /// evaluation's trial or job) to a record outside the history is set to null and listed in
  /// detached_links.
  /// @return nullopt if there is no such axis.
  virtual std::optional<AxisHistory> export_axis(Id axis_id) = 0;
  /// Writes a history in one write transaction keeping every id, stamp, status and signal. A record
  /// whose id exists in the target with identical content (every field, every signal byte; an ILC
  /// session with its iterations and signals, a controller with its signals, a tuning session with
  /// its tasks) is skipped; so re-importing a history is a no-op, and two histories that share a
  /// reference import one after the other. The id sequences are advanced past the imported ids, so
  /// that later creates never collide with them.
  /// @throws fftune::InvalidArgument naming the record and field if the history is not
  ///         self-contained (a record on another axis, a reference, trial or job named but missing,
  ///         two records with one id) or a record fails the checks of its create_* (signal lengths,
  ///         duplicate signal names, a controller's sample time …); StorageError(kConflict) "KIND ID
  ///         exists in the target with different content (FIELD differs)" for the first record that
  ///         differs. Nothing is written then.
  virtual ImportOutcome import_history(const AxisHistory& history) = 0;

  // API tokens. The server hashes; storage keeps the record (never the secret).
  /// Stores the token, created_at = clock(), not revoked.
  /// @throws StorageError(kConflict) naming the key_id if a token with it exists (nothing written);
  ///         fftune::InvalidArgument("key_id" / "user" / "salt_hex" / "hash_hex") if one is empty.
  virtual TokenRecord create_token(const NewToken& token) = 0;
  virtual std::optional<TokenRecord> get_token(const std::string& key_id) = 0;
  /// Every token, oldest first, revoked ones included.
  virtual std::vector<TokenRecord> list_tokens() = 0;
  /// Sets revoked_at = clock() once: revoking again keeps the first time and returns true.
  /// @return false if there is no such token.
  virtual bool revoke_token(const std::string& key_id) = 0;
};

/// Opens (creating if needed) the storage named by a URL and applies pending migrations:
///  - "sqlite:PATH" (PATH relative to the working directory; parent directories are created);
///  - "postgresql://user[:password]@host[:port]/db[?param=value&…]" or "postgres://…", any libpq
///    URL parameter included (?host=/socket/dir for a Unix socket, sslmode=…,
///    options=-csearch_path%3Dschema for a schema other than public). The database must exist.
/// @throws StorageError(kUnavailable) if it cannot be opened or reached; std::invalid_argument for
///         an unknown URL scheme (the message lists the known ones).
std::unique_ptr<Repository> open_repository(const std::string& url);

}  // namespace fftune::storage
