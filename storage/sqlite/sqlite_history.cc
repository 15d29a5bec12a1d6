// SqliteRepository: export and import of an axis's history (storage/common/history_driver.h).
// Every insert names its id and stamps; an explicit rowid raises the table's AUTOINCREMENT counter
// (sqlite_sequence) to at least that id, inside the transaction, so nothing else is needed for
// later creates to get fresh ids.
#include "storage/common/history_driver.h"
#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

namespace {

// The history driver's Store on one connection inside the caller's transaction.
class SqliteHistoryStore {
 public:
  explicit SqliteHistoryStore(Connection& connection) : connection_(connection) {}

  std::optional<AxisRecord> find_axis(Id id) { return sqlite::find_axis(connection_, id); }
  std::optional<ReferenceRecord> find_reference(Id id) { return sqlite::find_reference(connection_, id, true); }
  std::optional<TrialRecord> find_trial(Id id) { return sqlite::find_trial(connection_, id, true); }

  std::optional<IlcSessionHistory> find_ilc_session(Id id) {
    std::optional<IlcSessionRecord> session = sqlite::find_ilc_session(connection_, id);
    if (!session) return std::nullopt;
    return IlcSessionHistory{std::move(*session), find_ilc_iterations(connection_, id), load_ilc_signals(connection_, id)};
  }

  std::optional<JobHistory> find_job(Id id) {
    std::optional<JobRecord> job = sqlite::find_job(connection_, id);
    if (!job) return std::nullopt;
    return JobHistory{std::move(*job), load_signals(connection_, SignalOwner::kJob, id)};
  }

  std::optional<ControllerHistory> find_controller(Id id) {
    std::optional<ControllerRecord> controller = sqlite::find_controller(connection_, id);
    if (!controller) return std::nullopt;
    return ControllerHistory{std::move(*controller), load_signals(connection_, SignalOwner::kController, id),
                             find_controller_evaluations(connection_, id)};
  }

  std::optional<ControllerEvaluationRecord> find_evaluation(Id id) { return sqlite::find_evaluation(connection_, id); }

  std::optional<TuningSessionHistory> find_tuning_session(Id id) {
    std::optional<TuningSessionRecord> session = sqlite::find_tuning_session(connection_, id);
    if (!session) return std::nullopt;
    return TuningSessionHistory{std::move(*session), find_tuning_tasks(connection_, id)};
  }

  std::vector<Id> ids_on_axis(const char* table, Id axis_id) {
    auto select = connection_.prepare(std::string("SELECT id FROM ") + table + " WHERE axis_id = ? ORDER BY id");
    select->bind_int64(1, axis_id);
    std::vector<Id> ids;
    while (select->step()) ids.push_back(select->column_int64(0));
    return ids;
  }

  void advance_ids(const char* /*table*/, Id /*highest*/) {}  // AUTOINCREMENT follows explicit ids

  void insert_axis(const AxisRecord& axis) {
    auto insert = connection_.prepare(
        "INSERT INTO axes (id, name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, "
        "created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert->bind_int64(1, axis.id);
    insert->bind_text(2, axis.name);
    insert->bind_text(3, axis.preset);
    insert->bind_double(4, axis.sample_time_s);
    insert->bind_int64(5, axis.inputs);
    insert->bind_int64(6, axis.outputs);
    insert->bind_text(7, axis.structure);
    insert->bind_text(8, axis.definition_json);
    insert->bind_text(9, axis.stamp.created_at);
    insert->bind_text(10, axis.stamp.created_by);
    insert->bind_text(11, axis.updated_at);
    insert->run();
  }

  void insert_reference(const ReferenceRecord& reference) {
    {
      auto insert = connection_.prepare(
          "INSERT INTO references_ (id, name, kind, sample_time_s, params_json, length, channels, created_at, "
          "created_by) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, reference.id);
      insert->bind_text(2, reference.name);
      insert->bind_text(3, reference.kind);
      insert->bind_double(4, reference.sample_time_s);
      insert->bind_text(5, reference.params_json);
      insert->bind_int64(6, reference.length);
      insert->bind_int64(7, reference.channels);
      insert->bind_text(8, reference.stamp.created_at);
      insert->bind_text(9, reference.stamp.created_by);
      insert->run();
    }
    insert_signals(connection_, SignalOwner::kReference, reference.id, reference.signals);
  }

  void insert_trial(const TrialRecord& trial) {
    {
      auto insert = connection_.prepare(
          "INSERT INTO trials (id, axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
          "created_at, created_by) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, trial.id);
      insert->bind_int64(2, trial.axis_id);
      insert->bind_optional_int64(3, trial.reference_id);
      insert->bind_text(4, trial.source);
      insert->bind_text(5, trial.applied_json);
      insert->bind_text(6, trial.metrics_json);
      insert->bind_double(7, trial.sample_time_s);
      insert->bind_int64(8, trial.length);
      insert->bind_text(9, trial.stamp.created_at);
      insert->bind_text(10, trial.stamp.created_by);
      insert->run();
    }
    insert_signals(connection_, SignalOwner::kTrial, trial.id, trial.signals);
  }

  void insert_job(const JobHistory& history) {
    const JobRecord& job = history.job;
    {
      auto insert = connection_.prepare(
          "INSERT INTO jobs (id, kind, params_json, axis_id, status, progress, message, error, result_json, "
          "cancel_requested, worker, attempts, created_at, created_by, started_at, finished_at, updated_at, "
          "lease_expires_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, job.id);
      insert->bind_text(2, job.kind);
      insert->bind_text(3, job.params_json);
      insert->bind_optional_int64(4, job.axis_id);
      insert->bind_text(5, job.status);
      insert->bind_double(6, job.progress);
      insert->bind_text(7, job.message);
      insert->bind_text(8, job.error);
      insert->bind_text(9, job.result_json);
      insert->bind_int64(10, job.cancel_requested ? 1 : 0);
      insert->bind_text(11, job.worker);
      insert->bind_int64(12, job.attempts);
      insert->bind_text(13, job.stamp.created_at);
      insert->bind_text(14, job.stamp.created_by);
      bind_stamp(*insert, 15, job.started_at);  // "" is NULL, as the queue writes it
      bind_stamp(*insert, 16, job.finished_at);
      insert->bind_text(17, job.updated_at);
      bind_stamp(*insert, 18, job.lease_expires_at);
      insert->run();
    }
    insert_signals(connection_, SignalOwner::kJob, job.id, history.signals);
  }

  void insert_ilc_session(const IlcSessionHistory& history) {
    const IlcSessionRecord& session = history.session;
    {
      auto insert = connection_.prepare(
          "INSERT INTO ilc_sessions (id, axis_id, reference_id, stage, algorithm, settings_json, status, "
          "status_reason, iteration, created_at, created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, session.id);
      insert->bind_int64(2, session.axis_id);
      insert->bind_int64(3, session.reference_id);
      insert->bind_text(4, session.stage);
      insert->bind_text(5, session.algorithm);
      insert->bind_text(6, session.settings_json);
      insert->bind_text(7, session.status);
      insert->bind_text(8, session.status_reason);
      insert->bind_int64(9, session.iteration);
      insert->bind_text(10, session.stamp.created_at);
      insert->bind_text(11, session.stamp.created_by);
      insert->bind_text(12, session.updated_at);
      insert->run();
    }
    for (const IlcIterationRecord& iteration : history.iterations) {
      auto insert = connection_.prepare(
          "INSERT INTO ilc_iterations (session_id, iteration, trial_id, metrics_json, created_at) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind_int64(1, session.id);
      insert->bind_int64(2, iteration.iteration);
      insert->bind_int64(3, iteration.trial_id);
      insert->bind_text(4, iteration.metrics_json);
      insert->bind_text(5, iteration.created_at);
      insert->run();
    }
    for (const IlcSignalRecord& signal : history.signals) {
      insert_ilc_signal(connection_, session.id, signal.iteration, signal.signal);
    }
  }

  void insert_tuning_session(const TuningSessionHistory& history) {
    const TuningSessionRecord& session = history.session;
    {
      auto insert = connection_.prepare(
          "INSERT INTO tuning_sessions (id, axis_id, method, stage, settings_json, theta_json, status, "
          "status_reason, iteration, created_at, created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, session.id);
      insert->bind_int64(2, session.axis_id);
      insert->bind_text(3, session.method);
      insert->bind_text(4, session.stage);
      insert->bind_text(5, session.settings_json);
      insert->bind_text(6, session.theta_json);
      insert->bind_text(7, session.status);
      insert->bind_text(8, session.status_reason);
      insert->bind_int64(9, session.iteration);
      insert->bind_text(10, session.stamp.created_at);
      insert->bind_text(11, session.stamp.created_by);
      insert->bind_text(12, session.updated_at);
      insert->run();
    }
    for (const TuningTaskRecord& task : history.tasks) {
      auto insert = connection_.prepare(
          "INSERT INTO tuning_tasks (session_id, iteration, reference_id, trial_id, theta_json, metrics_json, "
          "created_at) VALUES (?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, session.id);
      insert->bind_int64(2, task.iteration);
      insert->bind_int64(3, task.reference_id);
      insert->bind_int64(4, task.trial_id);
      insert->bind_text(5, task.theta_json);
      insert->bind_text(6, task.metrics_json);
      insert->bind_text(7, task.created_at);
      insert->run();
    }
  }

  void insert_controller(const ControllerHistory& history) {
    const ControllerRecord& controller = history.controller;
    {
      auto insert = connection_.prepare(
          "INSERT INTO controllers (id, axis_id, kind, name, sample_time_s, definition_json, provenance_json, job_id, "
          "fit_error, evaluated_rms, evaluation_count, created_at, created_by) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, controller.id);
      insert->bind_int64(2, controller.axis_id);
      insert->bind_text(3, controller.kind);
      insert->bind_text(4, controller.name);
      insert->bind_double(5, controller.sample_time_s);
      insert->bind_text(6, controller.definition_json);
      insert->bind_text(7, controller.provenance_json);
      insert->bind_optional_int64(8, controller.job_id);
      insert->bind_optional_double(9, controller.fit_error);
      insert->bind_optional_double(10, controller.evaluated_rms);
      insert->bind_int64(11, controller.evaluation_count);
      insert->bind_text(12, controller.stamp.created_at);
      insert->bind_text(13, controller.stamp.created_by);
      insert->run();
    }
    insert_signals(connection_, SignalOwner::kController, controller.id, history.signals);
  }

  void insert_evaluation(const ControllerEvaluationRecord& evaluation) {
    auto insert = connection_.prepare(
        "INSERT INTO controller_evaluations (id, controller_id, reference_id, trial_id, job_id, rms, max_abs, "
        "metrics_json, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert->bind_int64(1, evaluation.id);
    insert->bind_int64(2, evaluation.controller_id);
    insert->bind_int64(3, evaluation.reference_id);
    insert->bind_optional_int64(4, evaluation.trial_id);
    insert->bind_optional_int64(5, evaluation.job_id);
    insert->bind_double(6, evaluation.rms);
    insert->bind_double(7, evaluation.max_abs);
    insert->bind_text(8, evaluation.metrics_json);
    insert->bind_text(9, evaluation.created_at);
    insert->run();
  }

 private:
  static void bind_stamp(Statement& statement, int index, const std::string& stamp) {
    if (stamp.empty()) {
      statement.bind_null(index);
    } else {
      statement.bind_text(index, stamp);
    }
  }

  Connection& connection_;
};

}  // namespace

std::optional<AxisHistory> SqliteRepository::export_axis(Id axis_id) {
  return read([axis_id](Connection& connection) {
    SqliteHistoryStore store(connection);
    return read_axis_history(store, axis_id);
  });
}

ImportOutcome SqliteRepository::import_history(const AxisHistory& history) {
  require_importable_history(history);
  return write([&history](Connection& connection) {
    SqliteHistoryStore store(connection);
    return write_axis_history(store, history);
  });
}

}  // namespace fftune::storage::sqlite
