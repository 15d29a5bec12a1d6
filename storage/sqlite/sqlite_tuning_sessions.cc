// SqliteRepository: tuning sessions and their tasks.
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

namespace {

constexpr const char* kSessionColumns =
    "id, axis_id, method, stage, settings_json, theta_json, status, status_reason, iteration, created_at, "
    "created_by, updated_at";

TuningSessionRecord read_session(const Statement& row) {
  TuningSessionRecord session;
  session.id = row.column_int64(0);
  session.axis_id = row.column_int64(1);
  session.method = row.column_text(2);
  session.stage = row.column_text(3);
  session.settings_json = row.column_text(4);
  session.theta_json = row.column_text(5);
  session.status = row.column_text(6);
  session.status_reason = row.column_text(7);
  session.iteration = static_cast<int>(row.column_int64(8));
  session.stamp.created_at = row.column_text(9);
  session.stamp.created_by = row.column_text(10);
  session.updated_at = row.column_text(11);
  return session;
}

TuningTaskRecord read_task(const Statement& row) {
  TuningTaskRecord task;
  task.iteration = static_cast<int>(row.column_int64(0));
  task.reference_id = row.column_int64(1);
  task.trial_id = row.column_int64(2);
  task.theta_json = row.column_text(3);
  task.metrics_json = row.column_text(4);
  task.created_at = row.column_text(5);
  return task;
}

}  // namespace

std::optional<TuningSessionRecord> find_tuning_session(Connection& connection, Id id) {
  auto select = connection.prepare(std::string("SELECT ") + kSessionColumns + " FROM tuning_sessions WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_session(*select);
}

std::vector<TuningTaskRecord> find_tuning_tasks(Connection& connection, Id session_id) {
  auto select = connection.prepare(
      "SELECT iteration, reference_id, trial_id, theta_json, metrics_json, created_at FROM tuning_tasks "
      "WHERE session_id = ? ORDER BY iteration");
  select->bind_int64(1, session_id);
  std::vector<TuningTaskRecord> tasks;
  while (select->step()) tasks.push_back(read_task(*select));
  return tasks;
}

TuningSessionRecord SqliteRepository::create_tuning_session(const NewTuningSession& session) {
  require_valid_tuning_session(session);
  TuningSessionRecord record;
  record.axis_id = session.axis_id;
  record.method = session.method;
  record.stage = session.stage;
  record.settings_json = session.settings_json;
  record.theta_json = session.theta_json;
  record.status = session.status;
  record.id = write([this, &record, &session](Connection& connection) {
    require_row(connection, "axes", "axis", session.axis_id, "tuning session");
    record.stamp = Stamp{clock_(), session.created_by};
    record.updated_at = record.stamp.created_at;
    auto insert = connection.prepare(
        "INSERT INTO tuning_sessions (axis_id, method, stage, settings_json, theta_json, status, status_reason, "
        "iteration, created_at, created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, '', 0, ?, ?, ?)");
    insert->bind_int64(1, record.axis_id);
    insert->bind_text(2, record.method);
    insert->bind_text(3, record.stage);
    insert->bind_text(4, record.settings_json);
    insert->bind_text(5, record.theta_json);
    insert->bind_text(6, record.status);
    insert->bind_text(7, record.stamp.created_at);
    insert->bind_text(8, record.stamp.created_by);
    insert->bind_text(9, record.updated_at);
    insert->run();
    return connection.last_insert_rowid();
  });
  return record;
}

std::optional<TuningSessionRecord> SqliteRepository::get_tuning_session(Id id) {
  return read([id](Connection& connection) { return find_tuning_session(connection, id); });
}

Page<TuningSessionRecord> SqliteRepository::list_tuning_sessions(const TuningSessionQuery& query) {
  Filter filter;
  if (query.axis_id) filter.add("axis_id = ?", *query.axis_id);
  if (query.status) filter.add("status = ?", *query.status);
  if (query.method) filter.add("method = ?", *query.method);
  add_stamp_filter(filter, query.stamp);
  return read([&](Connection& connection) {
    return list_page<TuningSessionRecord>(connection, "tuning_sessions", kSessionColumns, filter, query.limit,
                                          query.offset, read_session);
  });
}

Id SqliteRepository::record_tuning_step(Id session_id, const TuningStep& step) {
  require_valid_trial(step.trial);
  require_tuning_step_reference(step);
  return write([this, session_id, &step](Connection& connection) {
    require_step_fits_session(connection, "tuning_sessions", "tuning session", session_id, step.expected_iteration,
                              step.trial);
    const int iteration = step.expected_iteration;
    const std::string now = clock_();
    const Id trial_id = insert_trial(connection, step.trial, now);  // kConflict for a missing reference
    {
      auto insert = connection.prepare(
          "INSERT INTO tuning_tasks (session_id, iteration, reference_id, trial_id, theta_json, metrics_json, "
          "created_at) VALUES (?, ?, ?, ?, ?, ?, ?)");
      insert->bind_int64(1, session_id);
      insert->bind_int64(2, iteration);
      insert->bind_int64(3, *step.trial.reference_id);
      insert->bind_int64(4, trial_id);
      insert->bind_text(5, step.task_theta_json);
      insert->bind_text(6, step.metrics_json);
      insert->bind_text(7, now);
      insert->run();
    }
    auto update = connection.prepare(
        "UPDATE tuning_sessions SET theta_json = ?, iteration = ?, status = ?, status_reason = ?, updated_at = ? "
        "WHERE id = ?");
    update->bind_text(1, step.next_theta_json);
    update->bind_int64(2, iteration + 1);
    update->bind_text(3, step.status);
    update->bind_text(4, step.status_reason);
    update->bind_text(5, now);
    update->bind_int64(6, session_id);
    update->run();
    return trial_id;
  });
}

bool SqliteRepository::set_tuning_session_status(Id session_id, const std::string& status,
                                                 const std::string& reason) {
  return write([this, session_id, &status, &reason](Connection& connection) {
    return update_session_status(connection, "tuning_sessions", session_id, status, reason, clock_());
  });
}

std::vector<TuningTaskRecord> SqliteRepository::list_tuning_tasks(Id session_id) {
  return read([session_id](Connection& connection) { return find_tuning_tasks(connection, session_id); });
}

}  // namespace fftune::storage::sqlite
