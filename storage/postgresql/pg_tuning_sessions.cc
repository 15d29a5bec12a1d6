// PostgresRepository: tuning sessions and their tasks.
#include "storage/postgresql/pg_repository_internal.h"

namespace fftune::storage::postgresql {

namespace {

constexpr const char* kSessionColumns =
    "id, axis_id, method, stage, settings_json, theta_json, status, status_reason, iteration, created_at, "
    "created_by, updated_at";

TuningSessionRecord read_session(const pqxx::row& row) {
  TuningSessionRecord session;
  session.id = int8(row[0]);
  session.axis_id = int8(row[1]);
  session.method = text(row[2]);
  session.stage = text(row[3]);
  session.settings_json = text(row[4]);
  session.theta_json = text(row[5]);
  session.status = text(row[6]);
  session.status_reason = text(row[7]);
  session.iteration = static_cast<int>(int8(row[8]));
  session.stamp.created_at = text(row[9]);
  session.stamp.created_by = text(row[10]);
  session.updated_at = text(row[11]);
  return session;
}

TuningTaskRecord read_task(const pqxx::row& row) {
  TuningTaskRecord task;
  task.iteration = static_cast<int>(int8(row[0]));
  task.reference_id = int8(row[1]);
  task.trial_id = int8(row[2]);
  task.theta_json = text(row[3]);
  task.metrics_json = text(row[4]);
  task.created_at = text(row[5]);
  return task;
}

}  // namespace

std::optional<TuningSessionRecord> find_tuning_session(Transaction& transaction, Id id) {
  return find_by_id<TuningSessionRecord>(transaction, "tuning_sessions", kSessionColumns, id, read_session);
}

std::vector<TuningTaskRecord> find_tuning_tasks(Transaction& transaction, Id session_id) {
  std::vector<TuningTaskRecord> tasks;
  for (const pqxx::row& row : transaction.exec_params(
           "SELECT iteration, reference_id, trial_id, theta_json, metrics_json, created_at FROM tuning_tasks "
           "WHERE session_id = $1 ORDER BY iteration",
           session_id)) {
    tasks.push_back(read_task(row));
  }
  return tasks;
}

TuningSessionRecord PostgresRepository::create_tuning_session(const NewTuningSession& session) {
  require_valid_tuning_session(session);
  TuningSessionRecord record;
  record.axis_id = session.axis_id;
  record.method = session.method;
  record.stage = session.stage;
  record.settings_json = session.settings_json;
  record.theta_json = session.theta_json;
  record.status = session.status;
  record.id = write("create tuning session", [this, &record, &session](Transaction& transaction) {
    require_row(transaction, "axes", "axis", session.axis_id, "tuning session");
    record.stamp = Stamp{clock_(), session.created_by};
    record.updated_at = record.stamp.created_at;
    return returned_id(transaction.exec_params(
        "INSERT INTO tuning_sessions (axis_id, method, stage, settings_json, theta_json, status, status_reason, "
        "iteration, created_at, created_by, updated_at) VALUES ($1, $2, $3, $4, $5, $6, '', 0, $7, $8, $9) "
        "RETURNING id",
        record.axis_id, record.method, record.stage, record.settings_json, record.theta_json, record.status,
        record.stamp.created_at, record.stamp.created_by, record.updated_at));
  });
  return record;
}

std::optional<TuningSessionRecord> PostgresRepository::get_tuning_session(Id id) {
  return read("get tuning session", [id](Transaction& transaction) -> std::optional<TuningSessionRecord> {
    return find_tuning_session(transaction, id);
  });
}

Page<TuningSessionRecord> PostgresRepository::list_tuning_sessions(const TuningSessionQuery& query) {
  Filter filter;
  if (query.axis_id) filter.equals("axis_id", *query.axis_id);
  if (query.status) filter.equals("status", *query.status);
  if (query.method) filter.equals("method", *query.method);
  add_stamp_filter(filter, query.stamp);
  return read("list tuning sessions", [&](Transaction& transaction) {
    return list_page<TuningSessionRecord>(transaction, "tuning_sessions", kSessionColumns, filter, query.limit,
                                          query.offset, read_session);
  });
}

Id PostgresRepository::record_tuning_step(Id session_id, const TuningStep& step) {
  require_valid_trial(step.trial);
  require_tuning_step_reference(step);
  return write("record tuning step", [this, session_id, &step](Transaction& transaction) {
    require_step_fits_session(transaction, "tuning_sessions", "tuning session", session_id, step.expected_iteration,
                              step.trial);
    const int iteration = step.expected_iteration;
    const std::string now = clock_();
    const Id trial_id = insert_trial(transaction, step.trial, now);  // kConflict for a missing reference
    transaction.exec_params(
        "INSERT INTO tuning_tasks (session_id, iteration, reference_id, trial_id, theta_json, metrics_json, "
        "created_at) VALUES ($1, $2, $3, $4, $5, $6, $7)",
        session_id, iteration, *step.trial.reference_id, trial_id, step.task_theta_json, step.metrics_json, now);
    transaction.exec_params(
        "UPDATE tuning_sessions SET theta_json = $1, iteration = $2, status = $3, status_reason = $4, "
        "updated_at = $5 WHERE id = $6",
        step.next_theta_json, iteration + 1, step.status, step.status_reason, now, session_id);
    return trial_id;
  });
}

bool PostgresRepository::set_tuning_session_status(Id session_id, const std::string& status,
                                                   const std::string& reason) {
  return write("set tuning session status", [this, session_id, &status, &reason](Transaction& transaction) {
    return update_session_status(transaction, "tuning_sessions", session_id, status, reason, clock_());
  });
}

std::vector<TuningTaskRecord> PostgresRepository::list_tuning_tasks(Id session_id) {
  return read("list tuning tasks",
              [session_id](Transaction& transaction) { return find_tuning_tasks(transaction, session_id); });
}

}  // namespace fftune::storage::postgresql
