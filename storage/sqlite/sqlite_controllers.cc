// SqliteRepository: candidate feedforward controllers, their signals and their evaluations.
#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"
#include "storage/sql/controller_rows.h"

namespace fftune::storage::sqlite {

namespace {

using sql::kControllerColumns;
using sql::kEvaluationColumns;

ControllerRecord read_controller(const Statement& row) { return sql::read_controller(StatementRow{row}); }
ControllerEvaluationRecord read_evaluation(const Statement& row) { return sql::read_evaluation(StatementRow{row}); }

}  // namespace

std::optional<ControllerRecord> find_controller(Connection& connection, Id id) {
  auto select = connection.prepare(std::string("SELECT ") + kControllerColumns + " FROM controllers WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_controller(*select);
}

std::vector<ControllerEvaluationRecord> find_controller_evaluations(Connection& connection, Id controller_id) {
  auto select = connection.prepare(std::string("SELECT ") + kEvaluationColumns + " " + sql::kEvaluationsOfController);
  select->bind_int64(1, controller_id);
  std::vector<ControllerEvaluationRecord> evaluations;
  while (select->step()) evaluations.push_back(read_evaluation(*select));
  return evaluations;
}

std::optional<ControllerEvaluationRecord> find_evaluation(Connection& connection, Id id) {
  auto select =
      connection.prepare(std::string("SELECT ") + kEvaluationColumns + " FROM controller_evaluations WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_evaluation(*select);
}

ControllerRecord SqliteRepository::create_controller(const NewController& controller) {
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
  record.id = write([this, &record, &controller](Connection& connection) {
    require_row(connection, "axes", "axis", controller.axis_id, "controller");
    if (controller.job_id) require_row(connection, "jobs", "job", *controller.job_id, "controller");
    record.stamp = Stamp{clock_(), controller.created_by};
    {
      auto insert = connection.prepare(sql::kInsertController);
      insert->bind_int64(1, record.axis_id);
      insert->bind_text(2, record.kind);
      insert->bind_text(3, record.name);
      insert->bind_double(4, record.sample_time_s);
      insert->bind_text(5, record.definition_json);
      insert->bind_text(6, record.provenance_json);
      insert->bind_optional_int64(7, record.job_id);
      insert->bind_optional_double(8, record.fit_error);
      insert->bind_text(9, record.stamp.created_at);
      insert->bind_text(10, record.stamp.created_by);
      insert->run();
    }
    const Id id = connection.last_insert_rowid();
    insert_signals(connection, SignalOwner::kController, id, controller.signals);
    return id;
  });
  return record;
}

std::optional<ControllerRecord> SqliteRepository::get_controller(Id id) {
  return read([id](Connection& connection) { return find_controller(connection, id); });
}

Page<ControllerRecord> SqliteRepository::list_controllers(const ControllerQuery& query) {
  Filter filter;
  if (query.axis_id) filter.add("axis_id = ?", *query.axis_id);
  if (query.kind) filter.add("kind = ?", *query.kind);
  if (query.job_id) filter.add("job_id = ?", *query.job_id);
  add_stamp_filter(filter, query.stamp);
  return read([&](Connection& connection) {
    return list_page<ControllerRecord>(connection, "controllers", kControllerColumns, filter, query.limit,
                                       query.offset, read_controller, sql::controller_order(query.order));
  });
}

std::vector<std::string> SqliteRepository::list_controller_signal_names(Id controller_id) {
  return read([controller_id](Connection& connection) {
    return load_signal_names(connection, SignalOwner::kController, controller_id);
  });
}

std::optional<Signal> SqliteRepository::get_controller_signal(Id controller_id, const std::string& name) {
  return read([controller_id, &name](Connection& connection) {
    return load_signal(connection, SignalOwner::kController, controller_id, name);
  });
}

ControllerEvaluationRecord SqliteRepository::add_controller_evaluation(const NewControllerEvaluation& evaluation) {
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
  record.id = write([this, &record](Connection& connection) {
    require_row(connection, "controllers", "controller", record.controller_id, "evaluation");
    require_row(connection, "references_", "reference", record.reference_id, "evaluation");
    if (record.trial_id) require_row(connection, "trials", "trial", *record.trial_id, "evaluation");
    if (record.job_id) require_row(connection, "jobs", "job", *record.job_id, "evaluation");
    record.created_at = clock_();
    {
      auto insert = connection.prepare(sql::kInsertEvaluation);
      insert->bind_int64(1, record.controller_id);
      insert->bind_int64(2, record.reference_id);
      insert->bind_optional_int64(3, record.trial_id);
      insert->bind_optional_int64(4, record.job_id);
      insert->bind_double(5, record.rms);
      insert->bind_double(6, record.max_abs);
      insert->bind_text(7, record.metrics_json);
      insert->bind_text(8, record.created_at);
      insert->run();
    }
    const Id id = connection.last_insert_rowid();
    // The newest evaluation is this one: its rms becomes the controller's.
    auto update = connection.prepare(sql::kUpdateEvaluatedRms);
    update->bind_double(1, record.rms);
    update->bind_int64(2, record.controller_id);
    update->run();
    return id;
  });
  return record;
}

std::vector<ControllerEvaluationRecord> SqliteRepository::list_controller_evaluations(Id controller_id) {
  return read([controller_id](Connection& connection) { return find_controller_evaluations(connection, controller_id); });
}

std::vector<ControllerEvaluationRecord> SqliteRepository::list_axis_evaluations(Id axis_id, int limit) {
  require_evaluation_limit(limit);
  return read([axis_id, limit](Connection& connection) {
    auto select = connection.prepare(std::string("SELECT ") + kEvaluationColumns + " " + sql::kEvaluationsOfAxis);
    select->bind_int64(1, axis_id);
    select->bind_int64(2, limit);
    std::vector<ControllerEvaluationRecord> evaluations;
    while (select->step()) evaluations.push_back(read_evaluation(*select));
    return evaluations;
  });
}

}  // namespace fftune::storage::sqlite
