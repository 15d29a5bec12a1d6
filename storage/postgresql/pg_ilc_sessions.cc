// PostgresRepository: ILC sessions, their iterations and learned signals.
#include "storage/postgresql/pg_signal_table.h"

namespace fftune::storage::postgresql {

namespace {

constexpr const char* kSessionColumns =
    "id, axis_id, reference_id, stage, algorithm, settings_json, status, status_reason, iteration, created_at, "
    "created_by, updated_at";

IlcSessionRecord read_session(const pqxx::row& row) {
  IlcSessionRecord session;
  session.id = int8(row[0]);
  session.axis_id = int8(row[1]);
  session.reference_id = int8(row[2]);
  session.stage = text(row[3]);
  session.algorithm = text(row[4]);
  session.settings_json = text(row[5]);
  session.status = text(row[6]);
  session.status_reason = text(row[7]);
  session.iteration = static_cast<int>(int8(row[8]));
  session.stamp.created_at = text(row[9]);
  session.stamp.created_by = text(row[10]);
  session.updated_at = text(row[11]);
  return session;
}

}  // namespace

std::optional<IlcSessionRecord> find_ilc_session(Transaction& transaction, Id id) {
  return find_by_id<IlcSessionRecord>(transaction, "ilc_sessions", kSessionColumns, id, read_session);
}

std::vector<IlcIterationRecord> find_ilc_iterations(Transaction& transaction, Id session_id) {
  std::vector<IlcIterationRecord> iterations;
  for (const pqxx::row& row : transaction.exec_params(
           "SELECT iteration, trial_id, metrics_json, created_at FROM ilc_iterations WHERE session_id = $1 "
           "ORDER BY iteration",
           session_id)) {
    IlcIterationRecord iteration;
    iteration.iteration = static_cast<int>(int8(row[0]));
    iteration.trial_id = int8(row[1]);
    iteration.metrics_json = text(row[2]);
    iteration.created_at = text(row[3]);
    iterations.push_back(std::move(iteration));
  }
  return iterations;
}

IlcSessionRecord PostgresRepository::create_ilc_session(const NewIlcSession& session) {
  IlcSessionRecord record;
  record.axis_id = session.axis_id;
  record.reference_id = session.reference_id;
  record.stage = session.stage;
  record.algorithm = session.algorithm;
  record.settings_json = session.settings_json;
  record.status = session.status;
  record.id = write("create ILC session", [this, &record, &session](Transaction& transaction) {
    require_row(transaction, "axes", "axis", session.axis_id, "ILC session");
    require_row(transaction, "references_", "reference", session.reference_id, "ILC session");
    record.stamp = Stamp{clock_(), session.created_by};
    record.updated_at = record.stamp.created_at;
    const Id id = returned_id(transaction.exec_params(
        "INSERT INTO ilc_sessions (axis_id, reference_id, stage, algorithm, settings_json, status, status_reason, "
        "iteration, created_at, created_by, updated_at) VALUES ($1, $2, $3, $4, $5, $6, '', 0, $7, $8, $9) "
        "RETURNING id",
        record.axis_id, record.reference_id, record.stage, record.algorithm, record.settings_json, record.status,
        record.stamp.created_at, record.stamp.created_by, record.updated_at));
    insert_ilc_signal(transaction, id, 0, session.initial_signal);
    return id;
  });
  return record;
}

std::optional<IlcSessionRecord> PostgresRepository::get_ilc_session(Id id) {
  return read("get ILC session", [id](Transaction& transaction) -> std::optional<IlcSessionRecord> {
    return find_ilc_session(transaction, id);
  });
}

Page<IlcSessionRecord> PostgresRepository::list_ilc_sessions(const IlcSessionQuery& query) {
  Filter filter;
  if (query.axis_id) filter.equals("axis_id", *query.axis_id);
  if (query.status) filter.equals("status", *query.status);
  if (query.algorithm) filter.equals("algorithm", *query.algorithm);
  add_stamp_filter(filter, query.stamp);
  return read("list ILC sessions", [&](Transaction& transaction) {
    return list_page<IlcSessionRecord>(transaction, "ilc_sessions", kSessionColumns, filter, query.limit,
                                       query.offset, read_session);
  });
}

Id PostgresRepository::record_ilc_step(Id session_id, const IlcStep& step) {
  require_valid_trial(step.trial);
  return write("record ILC step", [this, session_id, &step](Transaction& transaction) {
    require_step_fits_session(transaction, "ilc_sessions", "ILC session", session_id, step.expected_iteration,
                              step.trial);
    const int iteration = step.expected_iteration;
    const std::string now = clock_();
    const Id trial_id = insert_trial(transaction, step.trial, now);
    transaction.exec_params(
        "INSERT INTO ilc_iterations (session_id, iteration, trial_id, metrics_json, created_at) "
        "VALUES ($1, $2, $3, $4, $5)",
        session_id, iteration, trial_id, step.metrics_json, now);
    if (step.next_signal) insert_ilc_signal(transaction, session_id, iteration + 1, *step.next_signal);
    transaction.exec_params(
        "UPDATE ilc_sessions SET iteration = $1, status = $2, status_reason = $3, updated_at = $4 WHERE id = $5",
        iteration + 1, step.status, step.status_reason, now, session_id);
    return trial_id;
  });
}

bool PostgresRepository::set_ilc_session_status(Id session_id, const std::string& status, const std::string& reason) {
  return write("set ILC session status", [this, session_id, &status, &reason](Transaction& transaction) {
    return update_session_status(transaction, "ilc_sessions", session_id, status, reason, clock_());
  });
}

std::vector<IlcIterationRecord> PostgresRepository::list_ilc_iterations(Id session_id) {
  return read("list ILC iterations",
              [session_id](Transaction& transaction) { return find_ilc_iterations(transaction, session_id); });
}

std::optional<Signal> PostgresRepository::get_ilc_signal(Id session_id, int iteration) {
  return read("get ILC signal", [session_id, iteration](Transaction& transaction) {
    return load_ilc_signal(transaction, session_id, iteration);
  });
}

}  // namespace fftune::storage::postgresql
