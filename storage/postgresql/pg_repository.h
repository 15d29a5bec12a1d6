#pragma once
/// @file
/// The PostgreSQL backend of the Repository (URL "postgresql://user@host:port/db" or
/// "postgres://…", with any libpq URL parameters such as ?host=/socket/dir). Several fftuned
/// processes, on one host or many, may share one database: the job queue hands each job to one
/// worker (SELECT … FOR UPDATE SKIP LOCKED) under a lease of the database server's clock. The
/// schema, the semantics and their differences from SQLite are in docs/storage.md.
///
/// Concurrency model:
///  - a pool of connections (storage/common/connection_pool.h) gives each calling thread a
///    connection of its own for the duration of one method, opened on demand up to
///    PostgresOptions::max_connections;
///  - every write is one READ COMMITTED transaction that locks the rows its checks depend on
///    (FOR UPDATE / FOR KEY SHARE) before it decides, so that the same checks as SQLite's hold
///    against concurrent daemons; every read is one REPEATABLE READ, READ ONLY transaction (a
///    list's page and its total come from one snapshot);
///  - a lost connection (server restart, pg_terminate_backend, network) is dropped together with
///    the pool's idle connections, and the call is tried once more on a fresh connection when
///    nothing can have been written (the loss came before COMMIT); a loss during COMMIT is
///    kUnavailable ("may or may not have been stored"). So a restarted server is picked up by the
///    next call, without restarting fftuned.
/// Every public method is thread-safe. The destructor must not run concurrently with any of them.

#include <chrono>
#include <memory>
#include <string>

#include "storage/clock.h"
#include "storage/repository.h"

namespace fftune::storage::postgresql {

class Connection;
class ConnectionPool;

/// Settings of a PostgresRepository; the defaults are what open_repository() uses.
struct PostgresOptions {
  /// Source of created_at / updated_at / started_at / finished_at; empty means
  /// system_clock_utc_iso8601. Must be thread-safe. (Job leases use the server's clock instead.)
  Clock clock;
  /// Upper bound of open connections (≥ 1).
  int max_connections = 16;
  /// How long a call waits for a free connection, for a row lock held by another transaction
  /// (lock_timeout), and for the server to accept a connection (connect_timeout, unless the URL
  /// sets one), before it fails with kUnavailable.
  std::chrono::milliseconds timeout{5000};
};

/// A Repository on one PostgreSQL database (the tables live in the connection's current schema:
/// public, or the first schema of a search_path given in the URL, e.g.
/// ?options=-csearch_path%3Dfftune — that schema must exist).
class PostgresRepository final : public Repository {
 public:
  /// Connects and applies the pending migrations (pg_migrations.h).
  /// @throws std::invalid_argument if max_connections < 1; StorageError(kUnavailable) naming the URL
  ///         (password redacted) if the server cannot be reached, or if the schema is newer than this
  ///         build knows; another StorageError if a migration fails.
  explicit PostgresRepository(std::string url, PostgresOptions options = {});
  ~PostgresRepository() override;
  PostgresRepository(const PostgresRepository&) = delete;
  PostgresRepository& operator=(const PostgresRepository&) = delete;

  /// The URL as given, password redacted.
  std::string url() const;
  /// Connections open now (tests).
  int open_connections() const;

  std::string backend() const override { return "postgresql"; }
  int schema_version() override;

  // Every method keeps the contract documented in repository.h and, in detail, on SqliteRepository
  // (sqlite_repository.h): the same checks, the same outcomes, the same messages. Differences:
  //  - job leases: lease_expires_at = clock_timestamp() + lease on the database server;
  //    requeue_expired_jobs compares with the server's clock_timestamp();
  //  - claim_next_job: SELECT … FOR UPDATE SKIP LOCKED, so concurrent claimers never wait on each
  //    other and never get one job twice;
  //  - ids: a write refused after its row was inserted (a signal insert failing) leaves a gap in
  //    the ids (sequences are not transactional); refusals found by the checks before the insert
  //    (missing rows, stale iterations, bad records) take no id, as with SQLite.
  AxisRecord create_axis(const NewAxis& axis) override;
  std::optional<AxisRecord> get_axis(Id id) override;
  Page<AxisRecord> list_axes(const AxisQuery& query) override;
  std::optional<AxisRecord> update_axis(Id id, const AxisUpdate& update) override;
  DeleteOutcome delete_axis(Id id, bool cascade) override;

  ReferenceRecord create_reference(const NewReference& reference) override;
  std::optional<ReferenceRecord> get_reference(Id id, bool with_signals) override;
  Page<ReferenceRecord> list_references(const ReferenceQuery& query) override;

  TrialRecord create_trial(const NewTrial& trial) override;
  std::optional<TrialRecord> get_trial(Id id, bool with_signals) override;
  Page<TrialRecord> list_trials(const TrialQuery& query) override;

  IlcSessionRecord create_ilc_session(const NewIlcSession& session) override;
  std::optional<IlcSessionRecord> get_ilc_session(Id id) override;
  Page<IlcSessionRecord> list_ilc_sessions(const IlcSessionQuery& query) override;
  Id record_ilc_step(Id session_id, const IlcStep& step) override;
  bool set_ilc_session_status(Id session_id, const std::string& status, const std::string& reason) override;
  std::vector<IlcIterationRecord> list_ilc_iterations(Id session_id) override;
  std::optional<Signal> get_ilc_signal(Id session_id, int iteration) override;

  JobRecord create_job(const NewJob& job) override;
  std::optional<JobRecord> get_job(Id id) override;
  std::optional<std::string> get_job_status(Id id) override;
  Page<JobRecord> list_jobs(const JobQuery& query) override;
  std::optional<JobRecord> claim_next_job(const std::string& worker, std::chrono::milliseconds lease) override;
  bool renew_job_lease(Id id, const std::string& worker, std::chrono::milliseconds lease) override;
  bool update_job_progress(Id id, const std::string& worker, double progress, const std::string& message) override;
  void finish_job(Id id, const std::string& worker, const std::string& status, const std::string& result_json,
                  const std::string& error, const std::vector<NamedSignal>& signals) override;
  CancelOutcome request_job_cancel(Id id) override;
  int requeue_expired_jobs(int max_attempts) override;
  bool release_job(Id id, const std::string& worker, const std::string& message) override;
  std::vector<std::string> list_job_signal_names(Id job_id) override;
  std::optional<Signal> get_job_signal(Id job_id, const std::string& name) override;

  ControllerRecord create_controller(const NewController& controller) override;
  std::optional<ControllerRecord> get_controller(Id id) override;
  Page<ControllerRecord> list_controllers(const ControllerQuery& query) override;
  std::vector<std::string> list_controller_signal_names(Id controller_id) override;
  std::optional<Signal> get_controller_signal(Id controller_id, const std::string& name) override;
  ControllerEvaluationRecord add_controller_evaluation(const NewControllerEvaluation& evaluation) override;
  std::vector<ControllerEvaluationRecord> list_controller_evaluations(Id controller_id) override;
  std::vector<ControllerEvaluationRecord> list_axis_evaluations(Id axis_id, int limit) override;

  TuningSessionRecord create_tuning_session(const NewTuningSession& session) override;
  std::optional<TuningSessionRecord> get_tuning_session(Id id) override;
  Page<TuningSessionRecord> list_tuning_sessions(const TuningSessionQuery& query) override;
  Id record_tuning_step(Id session_id, const TuningStep& step) override;
  bool set_tuning_session_status(Id session_id, const std::string& status, const std::string& reason) override;
  std::vector<TuningTaskRecord> list_tuning_tasks(Id session_id) override;

  /// One REPEATABLE READ, READ ONLY transaction (one snapshot).
  std::optional<AxisHistory> export_axis(Id axis_id) override;
  /// One READ COMMITTED transaction, serialized with other imports by an advisory lock. Explicit
  /// ids are inserted with OVERRIDING SYSTEM VALUE; before that, each id sequence is advanced
  /// (setval, never backwards) past the highest imported id, so that creates running meanwhile
  /// and later never collide with them. A sequence is not transactional: a refused import leaves
  /// it advanced (a gap in the ids, as any refused write may).
  ImportOutcome import_history(const AxisHistory& history) override;

  TokenRecord create_token(const NewToken& token) override;
  std::optional<TokenRecord> get_token(const std::string& key_id) override;
  std::vector<TokenRecord> list_tokens() override;
  bool revoke_token(const std::string& key_id) override;

 private:
  /// Runs body(transaction) in a READ COMMITTED write transaction on a borrowed connection;
  /// commits if it returns, rolls back if it throws. what names the operation in messages.
  template <typename Body>
  auto write(const char* what, Body&& body);
  /// Runs body(transaction) in a REPEATABLE READ, READ ONLY transaction.
  template <typename Body>
  auto read(const char* what, Body&& body);
  /// Runs attempt(connection) on a borrowed connection, once more on a fresh one if the first
  /// lost its connection; maps every failure to a StorageError.
  template <typename Attempt>
  auto with_connection(const char* what, Attempt&& attempt);

  std::string url_;  // as given (with its password: it is needed to reconnect)
  Clock clock_;
  std::unique_ptr<ConnectionPool> pool_;
};

}  // namespace fftune::storage::postgresql
