// SqliteRepository: trials.
#include "storage/sqlite/signal_table.h"
#include "storage/sqlite/sqlite_repository_internal.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::sqlite {

namespace {

using sql::kTrialColumns;

TrialRecord read_trial(const Statement& row) { return sql::read_trial(StatementRow{row}); }

}  // namespace

std::optional<TrialRecord> find_trial(Connection& connection, Id id, bool with_signals) {
  std::optional<TrialRecord> trial;
  {
    auto select = connection.prepare(std::string("SELECT ") + kTrialColumns + " FROM trials WHERE id = ?");
    select->bind_int64(1, id);
    if (!select->step()) return std::nullopt;
    trial = read_trial(*select);
  }
  if (with_signals) trial->signals = load_signals(connection, SignalOwner::kTrial, id);
  return trial;
}

Id insert_trial(Connection& connection, const NewTrial& trial, const std::string& created_at) {
  require_row(connection, "axes", "axis", trial.axis_id, "trial");
  if (trial.reference_id) require_row(connection, "references_", "reference", *trial.reference_id, "trial");
  {
    auto insert = connection.prepare(
        "INSERT INTO trials (axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
        "created_at, created_by) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert->bind_int64(1, trial.axis_id);
    insert->bind_optional_int64(2, trial.reference_id);
    insert->bind_text(3, trial.source);
    insert->bind_text(4, trial.applied_json);
    insert->bind_text(5, trial.metrics_json);
    insert->bind_double(6, trial.sample_time_s);
    insert->bind_int64(7, trial.length);
    insert->bind_text(8, created_at);
    insert->bind_text(9, trial.created_by);
    insert->run();
  }
  const Id id = connection.last_insert_rowid();
  insert_signals(connection, SignalOwner::kTrial, id, trial.signals);
  return id;
}

TrialRecord SqliteRepository::create_trial(const NewTrial& trial) {
  require_valid_trial(trial);
  TrialRecord record;
  record.axis_id = trial.axis_id;
  record.reference_id = trial.reference_id;
  record.source = trial.source;
  record.applied_json = trial.applied_json;
  record.metrics_json = trial.metrics_json;
  record.sample_time_s = trial.sample_time_s;
  record.length = trial.length;
  record.id = write([this, &record, &trial](Connection& connection) {
    record.stamp = Stamp{clock_(), trial.created_by};
    return insert_trial(connection, trial, record.stamp.created_at);
  });
  record.signals = trial.signals;
  return record;
}

std::optional<TrialRecord> SqliteRepository::get_trial(Id id, bool with_signals) {
  return read([id, with_signals](Connection& connection) { return find_trial(connection, id, with_signals); });
}

Page<TrialRecord> SqliteRepository::list_trials(const TrialQuery& query) {
  Filter filter;
  if (query.axis_id) filter.add("axis_id = ?", *query.axis_id);
  if (query.reference_id) filter.add("reference_id = ?", *query.reference_id);
  if (query.source) filter.add("source = ?", *query.source);
  add_stamp_filter(filter, query.stamp);
  return read([&](Connection& connection) {
    return list_page<TrialRecord>(connection, "trials", kTrialColumns, filter, query.limit, query.offset, read_trial);
  });
}

}  // namespace fftune::storage::sqlite
