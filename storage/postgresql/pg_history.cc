// PostgresRepository: export and import of an axis's history (storage/common/history_driver.h).
// Explicit ids go in with OVERRIDING SYSTEM VALUE (the ids are GENERATED ALWAYS AS IDENTITY);
// advance_ids moves each identity sequence past the imported ids before anything is inserted.
#include "storage/common/history_driver.h"
#include "storage/postgresql/pg_signal_table.h"

namespace fftune::storage::postgresql {

namespace {

// Serializes imports (two imports of one file would otherwise both find a record missing and
// race to insert it). The key is fftune's, next to the migrations' 7261066000001.
constexpr long long kImportLockKey = 7261066000002;

// The history driver's Store on the caller's transaction.
class PostgresHistoryStore {
 public:
  explicit PostgresHistoryStore(Transaction& transaction) : transaction_(transaction) {}

  std::optional<AxisRecord> find_axis(Id id) { return postgresql::find_axis(transaction_, id, false); }
  std::optional<ReferenceRecord> find_reference(Id id) { return postgresql::find_reference(transaction_, id, true); }
  std::optional<TrialRecord> find_trial(Id id) { return postgresql::find_trial(transaction_, id, true); }

  std::optional<IlcSessionHistory> find_ilc_session(Id id) {
    std::optional<IlcSessionRecord> session = postgresql::find_ilc_session(transaction_, id);
    if (!session) return std::nullopt;
    return IlcSessionHistory{std::move(*session), find_ilc_iterations(transaction_, id),
                             load_ilc_signals(transaction_, id)};
  }

  std::optional<JobHistory> find_job(Id id) {
    std::optional<JobRecord> job = postgresql::find_job(transaction_, id);
    if (!job) return std::nullopt;
    return JobHistory{std::move(*job), load_signals(transaction_, SignalOwner::kJob, id)};
  }

  std::optional<ControllerHistory> find_controller(Id id) {
    std::optional<ControllerRecord> controller = postgresql::find_controller(transaction_, id);
    if (!controller) return std::nullopt;
    return ControllerHistory{std::move(*controller), load_signals(transaction_, SignalOwner::kController, id),
                             find_controller_evaluations(transaction_, id)};
  }

  std::optional<ControllerEvaluationRecord> find_evaluation(Id id) {
    return postgresql::find_evaluation(transaction_, id);
  }

  std::optional<TuningSessionHistory> find_tuning_session(Id id) {
    std::optional<TuningSessionRecord> session = postgresql::find_tuning_session(transaction_, id);
    if (!session) return std::nullopt;
    return TuningSessionHistory{std::move(*session), find_tuning_tasks(transaction_, id)};
  }

  std::vector<Id> ids_on_axis(const char* table, Id axis_id) {
    std::vector<Id> ids;
    for (const pqxx::row& row :
         transaction_.exec_params(std::string("SELECT id FROM ") + table + " WHERE axis_id = $1 ORDER BY id", axis_id)) {
      ids.push_back(int8(row[0]));
    }
    return ids;
  }

  // table is a constant of highest_ids(). setval(…, n) makes the next id n + 1; a sequence that is
  // already past n is left alone.
  void advance_ids(const char* table, Id highest) {
    transaction_.exec_params(std::string("SELECT setval(s, $1) FROM (SELECT pg_get_serial_sequence('") + table +
                                 "', 'id')::regclass AS s) AS q WHERE coalesce(pg_sequence_last_value(s), 0) < $1",
                             highest);
  }

  void insert_axis(const AxisRecord& axis) {
    transaction_.exec_params(
        "INSERT INTO axes (id, name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, "
        "created_by, updated_at) OVERRIDING SYSTEM VALUE VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11)",
        axis.id, axis.name, axis.preset, float8_text(axis.sample_time_s), axis.inputs, axis.outputs, axis.structure,
        axis.definition_json, axis.stamp.created_at, axis.stamp.created_by, axis.updated_at);
  }

  void insert_reference(const ReferenceRecord& reference) {
    transaction_.exec_params(
        "INSERT INTO references_ (id, name, kind, sample_time_s, params_json, length, channels, created_at, "
        "created_by) OVERRIDING SYSTEM VALUE VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
        reference.id, reference.name, reference.kind, float8_text(reference.sample_time_s), reference.params_json,
        reference.length, reference.channels, reference.stamp.created_at, reference.stamp.created_by);
    insert_signals(transaction_, SignalOwner::kReference, reference.id, reference.signals);
  }

  void insert_trial(const TrialRecord& trial) {
    transaction_.exec_params(
        "INSERT INTO trials (id, axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
        "created_at, created_by) OVERRIDING SYSTEM VALUE VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10)",
        trial.id, trial.axis_id, nullable_int8(trial.reference_id), trial.source, trial.applied_json,
        trial.metrics_json, float8_text(trial.sample_time_s), trial.length, trial.stamp.created_at,
        trial.stamp.created_by);
    insert_signals(transaction_, SignalOwner::kTrial, trial.id, trial.signals);
  }

  void insert_job(const JobHistory& history) {
    const JobRecord& job = history.job;
    transaction_.exec_params(
        "INSERT INTO jobs (id, kind, params_json, axis_id, status, progress, message, error, result_json, "
        "cancel_requested, worker, attempts, created_at, created_by, started_at, finished_at, updated_at, "
        "lease_expires_at) OVERRIDING SYSTEM VALUE VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, "
        "$14, $15, $16, $17, $18::timestamptz)",
        job.id, job.kind, job.params_json, nullable_int8(job.axis_id), job.status, float8_text(job.progress),
        job.message, job.error, job.result_json, job.cancel_requested, job.worker, job.attempts,
        job.stamp.created_at, job.stamp.created_by, nullable_text(job.started_at), nullable_text(job.finished_at),
        job.updated_at, nullable_text(job.lease_expires_at));
    insert_signals(transaction_, SignalOwner::kJob, job.id, history.signals);
  }

  void insert_ilc_session(const IlcSessionHistory& history) {
    const IlcSessionRecord& session = history.session;
    transaction_.exec_params(
        "INSERT INTO ilc_sessions (id, axis_id, reference_id, stage, algorithm, settings_json, status, "
        "status_reason, iteration, created_at, created_by, updated_at) OVERRIDING SYSTEM VALUE "
        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12)",
        session.id, session.axis_id, session.reference_id, session.stage, session.algorithm, session.settings_json,
        session.status, session.status_reason, session.iteration, session.stamp.created_at, session.stamp.created_by,
        session.updated_at);
    for (const IlcIterationRecord& iteration : history.iterations) {
      transaction_.exec_params(
          "INSERT INTO ilc_iterations (session_id, iteration, trial_id, metrics_json, created_at) "
          "VALUES ($1, $2, $3, $4, $5)",
          session.id, iteration.iteration, iteration.trial_id, iteration.metrics_json, iteration.created_at);
    }
    for (const IlcSignalRecord& signal : history.signals) {
      insert_ilc_signal(transaction_, session.id, signal.iteration, signal.signal);
    }
  }

  void insert_tuning_session(const TuningSessionHistory& history) {
    const TuningSessionRecord& session = history.session;
    transaction_.exec_params(
        "INSERT INTO tuning_sessions (id, axis_id, method, stage, settings_json, theta_json, status, "
        "status_reason, iteration, created_at, created_by, updated_at) OVERRIDING SYSTEM VALUE "
        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12)",
        session.id, session.axis_id, session.method, session.stage, session.settings_json, session.theta_json,
        session.status, session.status_reason, session.iteration, session.stamp.created_at, session.stamp.created_by,
        session.updated_at);
    for (const TuningTaskRecord& task : history.tasks) {
      transaction_.exec_params(
          "INSERT INTO tuning_tasks (session_id, iteration, reference_id, trial_id, theta_json, metrics_json, "
          "created_at) VALUES ($1, $2, $3, $4, $5, $6, $7)",
          session.id, task.iteration, task.reference_id, task.trial_id, task.theta_json, task.metrics_json,
          task.created_at);
    }
  }

  void insert_controller(const ControllerHistory& history) {
    const ControllerRecord& controller = history.controller;
    transaction_.exec_params(
        "INSERT INTO controllers (id, axis_id, kind, name, sample_time_s, definition_json, provenance_json, job_id, "
        "fit_error, evaluated_rms, evaluation_count, created_at, created_by) OVERRIDING SYSTEM VALUE "
        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13)",
        controller.id, controller.axis_id, controller.kind, controller.name, float8_text(controller.sample_time_s),
        controller.definition_json, controller.provenance_json, nullable_int8(controller.job_id),
        nullable_float8(controller.fit_error), nullable_float8(controller.evaluated_rms), controller.evaluation_count,
        controller.stamp.created_at, controller.stamp.created_by);
    insert_signals(transaction_, SignalOwner::kController, controller.id, history.signals);
  }

  void insert_evaluation(const ControllerEvaluationRecord& evaluation) {
    transaction_.exec_params(
        "INSERT INTO controller_evaluations (id, controller_id, reference_id, trial_id, job_id, rms, max_abs, "
        "metrics_json, created_at) OVERRIDING SYSTEM VALUE VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
        evaluation.id, evaluation.controller_id, evaluation.reference_id, nullable_int8(evaluation.trial_id),
        nullable_int8(evaluation.job_id), float8_text(evaluation.rms), float8_text(evaluation.max_abs),
        evaluation.metrics_json, evaluation.created_at);
  }

 private:
  Transaction& transaction_;
};

}  // namespace

std::optional<AxisHistory> PostgresRepository::export_axis(Id axis_id) {
  return read("export axis", [axis_id](Transaction& transaction) {
    PostgresHistoryStore store(transaction);
    return read_axis_history(store, axis_id);
  });
}

ImportOutcome PostgresRepository::import_history(const AxisHistory& history) {
  require_importable_history(history);
  return write("import history", [&history](Transaction& transaction) {
    transaction.exec_params("SELECT pg_advisory_xact_lock($1)", kImportLockKey);
    PostgresHistoryStore store(transaction);
    return write_axis_history(store, history);
  });
}

}  // namespace fftune::storage::postgresql
