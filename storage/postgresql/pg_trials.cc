// PostgresRepository: trials.
#include "storage/postgresql/pg_signal_table.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::postgresql {

namespace {

using sql::kTrialColumns;

TrialRecord read_trial(const pqxx::row& row) { return sql::read_trial(PgRow{row}); }

}  // namespace

std::optional<TrialRecord> find_trial(Transaction& transaction, Id id, bool with_signals) {
  std::optional<TrialRecord> trial = find_by_id<TrialRecord>(transaction, "trials", kTrialColumns, id, read_trial);
  if (trial && with_signals) trial->signals = load_signals(transaction, SignalOwner::kTrial, id);
  return trial;
}

Id insert_trial(Transaction& transaction, const NewTrial& trial, const std::string& created_at) {
  require_row(transaction, "axes", "axis", trial.axis_id, "trial");
  if (trial.reference_id) require_row(transaction, "references_", "reference", *trial.reference_id, "trial");
  const Id id = returned_id(transaction.exec_params(
      "INSERT INTO trials (axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
      "created_at, created_by) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9) RETURNING id",
      trial.axis_id, nullable_int8(trial.reference_id), trial.source, trial.applied_json, trial.metrics_json,
      float8_text(trial.sample_time_s), trial.length, created_at, trial.created_by));
  insert_signals(transaction, SignalOwner::kTrial, id, trial.signals);
  return id;
}

TrialRecord PostgresRepository::create_trial(const NewTrial& trial) {
  require_valid_trial(trial);
  TrialRecord record;
  record.axis_id = trial.axis_id;
  record.reference_id = trial.reference_id;
  record.source = trial.source;
  record.applied_json = trial.applied_json;
  record.metrics_json = trial.metrics_json;
  record.sample_time_s = trial.sample_time_s;
  record.length = trial.length;
  record.id = write("create trial", [this, &record, &trial](Transaction& transaction) {
    record.stamp = Stamp{clock_(), trial.created_by};
    return insert_trial(transaction, trial, record.stamp.created_at);
  });
  record.signals = trial.signals;
  return record;
}

std::optional<TrialRecord> PostgresRepository::get_trial(Id id, bool with_signals) {
  return read("get trial", [id, with_signals](Transaction& transaction) -> std::optional<TrialRecord> {
    return find_trial(transaction, id, with_signals);
  });
}

Page<TrialRecord> PostgresRepository::list_trials(const TrialQuery& query) {
  Filter filter;
  if (query.axis_id) filter.equals("axis_id", *query.axis_id);
  if (query.reference_id) filter.equals("reference_id", *query.reference_id);
  if (query.source) filter.equals("source", *query.source);
  add_stamp_filter(filter, query.stamp);
  return read("list trials", [&](Transaction& transaction) {
    return list_page<TrialRecord>(transaction, "trials", kTrialColumns, filter, query.limit, query.offset,
                                  read_trial);
  });
}

}  // namespace fftune::storage::postgresql
