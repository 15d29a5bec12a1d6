// SqliteRepository: ILC sessions, their iterations and learned signals.
#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

namespace {

constexpr const char* kSessionColumns =
    "id, axis_id, reference_id, stage, algorithm, settings_json, status, status_reason, iteration, created_at, "
    "created_by, updated_at";

IlcSessionRecord read_session(const Statement& row) {
  IlcSessionRecord session;
  session.id = row.column_int64(0);
  session.axis_id = row.column_int64(1);
  session.reference_id = row.column_int64(2);
  session.stage = row.column_text(3);
  session.algorithm = row.column_text(4);
  session.settings_json = row.column_text(5);
  session.status = row.column_text(6);
  session.status_reason = row.column_text(7);
  session.iteration = static_cast<int>(row.column_int64(8));
  session.stamp.created_at = row.column_text(9);
  session.stamp.created_by = row.column_text(10);
  session.updated_at = row.column_text(11);
  return session;
}

}  // namespace

std::optional<IlcSessionRecord> find_ilc_session(Connection& connection, Id id) {
  auto select = connection.prepare(std::string("SELECT ") + kSessionColumns + " FROM ilc_sessions WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_session(*select);
}

std::vector<IlcIterationRecord> find_ilc_iterations(Connection& connection, Id session_id) {
  auto select = connection.prepare(
      "SELECT iteration, trial_id, metrics_json, created_at FROM ilc_iterations WHERE session_id = ? "
      "ORDER BY iteration");
  select->bind_int64(1, session_id);
  std::vector<IlcIterationRecord> iterations;
  while (select->step()) {
    IlcIterationRecord iteration;
    iteration.iteration = static_cast<int>(select->column_int64(0));
    iteration.trial_id = select->column_int64(1);
    iteration.metrics_json = select->column_text(2);
    iteration.created_at = select->column_text(3);
    iterations.push_back(std::move(iteration));
  }
  return iterations;
}

IlcSessionRecord SqliteRepository::create_ilc_session(const NewIlcSession& session) {
  IlcSessionRecord record;
  record.axis_id = session.axis_id;
  record.reference_id = session.reference_id;
  record.stage = session.stage;
  record.algorithm = session.algorithm;
  record.settings_json = session.settings_json;
  record.status = session.status;
  record.id = write([this, &record, &session](Connection& connection) {
    require_row(connection, "axes", "axis", session.axis_id, "ILC session");
    require_row(connection, "references_", "reference", session.reference_id, "ILC session");
    record.stamp = Stamp{clock_(), session.created_by};
    record.updated_at = record.stamp.created_at;
    {
      auto insert = connection.prepare(
          "INSERT INTO ilc_sessions (axis_id, reference_id, stage, algorithm, settings_json, status, status_reason, "
          "iteration, created_at, created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, '', 0, ?, ?, ?)");
      insert->bind_int64(1, record.axis_id);
      insert->bind_int64(2, record.reference_id);
      insert->bind_text(3, record.stage);
      insert->bind_text(4, record.algorithm);
      insert->bind_text(5, record.settings_json);
      insert->bind_text(6, record.status);
      insert->bind_text(7, record.stamp.created_at);
      insert->bind_text(8, record.stamp.created_by);
      insert->bind_text(9, record.updated_at);
      insert->run();
    }
    const Id id = connection.last_insert_rowid();
    insert_ilc_signal(connection, id, 0, session.initial_signal);
    return id;
  });
  return record;
}

std::optional<IlcSessionRecord> SqliteRepository::get_ilc_session(Id id) {
  return read([id](Connection& connection) { return find_ilc_session(connection, id); });
}

Page<IlcSessionRecord> SqliteRepository::list_ilc_sessions(const IlcSessionQuery& query) {
  Filter filter;
  if (query.axis_id) filter.add("axis_id = ?", *query.axis_id);
  if (query.status) filter.add("status = ?", *query.status);
  if (query.algorithm) filter.add("algorithm = ?", *query.algorithm);
  add_stamp_filter(filter, query.stamp);
  return read([&](Connection& connection) {
    return list_page<IlcSessionRecord>(connection, "ilc_sessions", kSessionColumns, filter, query.limit, query.offset,
                                       read_session);
  });
}

Id SqliteRepository::record_ilc_step(Id session_id, const IlcStep& step) {
  require_valid_trial(step.trial);
  return write([this, session_id, &step](Connection& connection) {
    require_step_fits_session(connection, "ilc_sessions", "ILC session", session_id, step.expected_iteration,
                              step.trial);
    const int iteration = step.expected_iteration;
    const std::string now = clock_();
    const Id trial_id = insert_trial(connection, step.trial, now);
    {
      auto insert = connection.prepare(
          "INSERT INTO ilc_iterations (session_id, iteration, trial_id, metrics_json, created_at) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind_int64(1, session_id);
      insert->bind_int64(2, iteration);
      insert->bind_int64(3, trial_id);
      insert->bind_text(4, step.metrics_json);
      insert->bind_text(5, now);
      insert->run();
    }
    if (step.next_signal) insert_ilc_signal(connection, session_id, iteration + 1, *step.next_signal);
    auto update = connection.prepare(
        "UPDATE ilc_sessions SET iteration = ?, status = ?, status_reason = ?, updated_at = ? WHERE id = ?");
    update->bind_int64(1, iteration + 1);
    update->bind_text(2, step.status);
    update->bind_text(3, step.status_reason);
    update->bind_text(4, now);
    update->bind_int64(5, session_id);
    update->run();
    return trial_id;
  });
}

bool SqliteRepository::set_ilc_session_status(Id session_id, const std::string& status, const std::string& reason) {
  return write([this, session_id, &status, &reason](Connection& connection) {
    return update_session_status(connection, "ilc_sessions", session_id, status, reason, clock_());
  });
}

std::vector<IlcIterationRecord> SqliteRepository::list_ilc_iterations(Id session_id) {
  return read([session_id](Connection& connection) { return find_ilc_iterations(connection, session_id); });
}

std::optional<Signal> SqliteRepository::get_ilc_signal(Id session_id, int iteration) {
  return read([session_id, iteration](Connection& connection) {
    return load_ilc_signal(connection, session_id, iteration);
  });
}

}  // namespace fftune::storage::sqlite
