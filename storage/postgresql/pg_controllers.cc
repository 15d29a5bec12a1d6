// PostgresRepository: candidate feedforward controllers, their signals and their evaluations.
#include "storage/postgresql/pg_signal_table.h"
#include "storage/sql/controller_rows.h"

namespace fftune::storage::postgresql {

namespace {

using sql::kControllerColumns;
using sql::kEvaluationColumns;

ControllerRecord read_controller(const pqxx::row& row) { return sql::read_controller(PgRow{row}); }
ControllerEvaluationRecord read_evaluation(const pqxx::row& row) { return sql::read_evaluation(PgRow{row}); }

}  // namespace

std::optional<ControllerRecord> find_controller(Transaction& transaction, Id id) {
  return find_by_id<ControllerRecord>(transaction, "controllers", kControllerColumns, id, read_controller);
}

std::vector<ControllerEvaluationRecord> find_controller_evaluations(Transaction& transaction, Id controller_id) {
  std::vector<ControllerEvaluationRecord> evaluations;
  static const std::string select = std::string("SELECT ") + kEvaluationColumns + " " + pg_sql(sql::kEvaluationsOfController);
  for (const pqxx::row& row : transaction.exec_params(select, controller_id)) {
    evaluations.push_back(read_evaluation(row));
  }
  return evaluations;
}

std::optional<ControllerEvaluationRecord> find_evaluation(Transaction& transaction, Id id) {
  return find_by_id<ControllerEvaluationRecord>(transaction, "controller_evaluations", kEvaluationColumns, id,
                                                read_evaluation);
}

ControllerRecord PostgresRepository::create_controller(const NewController& controller) {
  require_valid_controller(controller);
  ControllerRecord record;
  record.axis_id = controller.axis_id;
  record.kind = controller.kind;
  record.name = controller.name;
  record.sample_time_s = controller.sample_time_s;
  record.definition_json = controller.definition_json;
  record.provenance_json = controller.provenance_json;
  record.job_id = controller.job_id;
  record.fit_error = controller.fit_error;
  record.id = write("create controller", [this, &record, &controller](Transaction& transaction) {
    require_row(transaction, "axes", "axis", controller.axis_id, "controller");
    if (controller.job_id) require_row(transaction, "jobs", "job", *controller.job_id, "controller");
    record.stamp = Stamp{clock_(), controller.created_by};
    static const std::string insert = sql::insert_returning_id(sql::kInsertController, sql::Dialect::kPostgres);
    const Id id = returned_id(transaction.exec_params(
        insert,
        record.axis_id, record.kind, record.name, float8_text(record.sample_time_s), record.definition_json,
        record.provenance_json, nullable_int8(record.job_id), nullable_float8(record.fit_error),
        record.stamp.created_at, record.stamp.created_by));
    insert_signals(transaction, SignalOwner::kController, id, controller.signals);
    return id;
  });
  return record;
}

std::optional<ControllerRecord> PostgresRepository::get_controller(Id id) {
  return read("get controller", [id](Transaction& transaction) -> std::optional<ControllerRecord> {
    return find_controller(transaction, id);
  });
}

Page<ControllerRecord> PostgresRepository::list_controllers(const ControllerQuery& query) {
  Filter filter;
  if (query.axis_id) filter.equals("axis_id", *query.axis_id);
  if (query.kind) filter.equals("kind", *query.kind);
  if (query.job_id) filter.equals("job_id", *query.job_id);
  add_stamp_filter(filter, query.stamp);
  return read("list controllers", [&](Transaction& transaction) {
    return list_page<ControllerRecord>(transaction, "controllers", kControllerColumns, filter, query.limit,
                                       query.offset, read_controller, sql::controller_order(query.order));
  });
}

std::vector<std::string> PostgresRepository::list_controller_signal_names(Id controller_id) {
  return read("list controller signals", [controller_id](Transaction& transaction) {
    return load_signal_names(transaction, SignalOwner::kController, controller_id);
  });
}

std::optional<Signal> PostgresRepository::get_controller_signal(Id controller_id, const std::string& name) {
  return read("get controller signal", [controller_id, &name](Transaction& transaction) {
    return load_signal(transaction, SignalOwner::kController, controller_id, name);
  });
}

ControllerEvaluationRecord PostgresRepository::add_controller_evaluation(const NewControllerEvaluation& evaluation) {
  require_magnitude(evaluation.rms, "rms");
  require_magnitude(evaluation.max_abs, "max_abs");
  ControllerEvaluationRecord record;
  record.controller_id = evaluation.controller_id;
  record.reference_id = evaluation.reference_id;
  record.trial_id = evaluation.trial_id;
  record.job_id = evaluation.job_id;
  record.rms = evaluation.rms;
  record.max_abs = evaluation.max_abs;
  record.metrics_json = evaluation.metrics_json;
  record.id = write("add controller evaluation", [this, &record](Transaction& transaction) {
    // The controller row is locked FOR UPDATE: evaluations of one controller queue up, so that
    // its evaluated_rms is that of the evaluation with the highest id.
    if (transaction.exec_params("SELECT 1 FROM controllers WHERE id = $1 FOR UPDATE", record.controller_id).empty()) {
      throw StorageError(StorageError::Kind::kConflict,
                         missing_row_message("controller", record.controller_id, "evaluation"));
    }
    require_row(transaction, "references_", "reference", record.reference_id, "evaluation");
    if (record.trial_id) require_row(transaction, "trials", "trial", *record.trial_id, "evaluation");
    if (record.job_id) require_row(transaction, "jobs", "job", *record.job_id, "evaluation");
    record.created_at = clock_();
    static const std::string insert = sql::insert_returning_id(sql::kInsertEvaluation, sql::Dialect::kPostgres);
    static const std::string update = pg_sql(sql::kUpdateEvaluatedRms);
    const Id id = returned_id(transaction.exec_params(
        insert,
        record.controller_id, record.reference_id, nullable_int8(record.trial_id), nullable_int8(record.job_id),
        float8_text(record.rms), float8_text(record.max_abs), record.metrics_json, record.created_at));
    transaction.exec_params(update, float8_text(record.rms), record.controller_id);
    return id;
  });
  return record;
}

std::vector<ControllerEvaluationRecord> PostgresRepository::list_controller_evaluations(Id controller_id) {
  return read("list controller evaluations", [controller_id](Transaction& transaction) {
    return find_controller_evaluations(transaction, controller_id);
  });
}

std::vector<ControllerEvaluationRecord> PostgresRepository::list_axis_evaluations(Id axis_id, int limit) {
  require_evaluation_limit(limit);
  return read("list axis evaluations", [axis_id, limit](Transaction& transaction) {
    std::vector<ControllerEvaluationRecord> evaluations;
    static const std::string select = std::string("SELECT ") + kEvaluationColumns + " " + pg_sql(sql::kEvaluationsOfAxis);
    for (const pqxx::row& row : transaction.exec_params(select, axis_id, limit)) {
      evaluations.push_back(read_evaluation(row));
    }
    return evaluations;
  });
}

}  // namespace fftune::storage::postgresql
