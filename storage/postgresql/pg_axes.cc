// PostgresRepository: axes.
#include "storage/postgresql/pg_repository_internal.h"

namespace fftune::storage::postgresql {

namespace {

constexpr const char* kAxisColumns =
    "id, name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, updated_at";

AxisRecord read_axis(const pqxx::row& row) {
  AxisRecord axis;
  axis.id = int8(row[0]);
  axis.name = text(row[1]);
  axis.preset = text(row[2]);
  axis.sample_time_s = float8(row[3]);
  axis.inputs = static_cast<int>(int8(row[4]));
  axis.outputs = static_cast<int>(int8(row[5]));
  axis.structure = text(row[6]);
  axis.definition_json = text(row[7]);
  axis.stamp.created_at = text(row[8]);
  axis.stamp.created_by = text(row[9]);
  axis.updated_at = text(row[10]);
  return axis;
}

// What refers to an axis (and blocks delete_axis without cascade), one query per table.
struct Dependent {
  const char* sql;
  const char* what;
};
constexpr Dependent kDependents[] = {
    {"SELECT 1 FROM trials WHERE axis_id = $1 LIMIT 1", "trials"},
    {"SELECT 1 FROM ilc_sessions WHERE axis_id = $1 LIMIT 1", "ILC sessions"},
    {"SELECT 1 FROM jobs WHERE axis_id = $1 LIMIT 1", "jobs"},
    {"SELECT 1 FROM controllers WHERE axis_id = $1 LIMIT 1", "controllers"},
    {"SELECT 1 FROM tuning_sessions WHERE axis_id = $1 LIMIT 1", "tuning sessions"},
};
// delete_axis with cascade, in SQLite's order (sqlite_axes.cc has the reasons).
constexpr const char* kCascadeDeletes[] = {
    "DELETE FROM controllers WHERE axis_id = $1",
    "DELETE FROM ilc_sessions WHERE axis_id = $1",
    "DELETE FROM tuning_sessions WHERE axis_id = $1",
    "DELETE FROM jobs WHERE axis_id = $1",
    "DELETE FROM trials WHERE axis_id = $1",
    "DELETE FROM axes WHERE id = $1",
};


}  // namespace

// The axis, locked FOR UPDATE when lock is set (update_axis).
std::optional<AxisRecord> find_axis(Transaction& transaction, Id id, bool lock) {
  const pqxx::result rows = transaction.exec_params(
      std::string("SELECT ") + kAxisColumns + " FROM axes WHERE id = $1" + (lock ? " FOR UPDATE" : ""), id);
  if (rows.empty()) return std::nullopt;
  return read_axis(rows[0]);
}

AxisRecord PostgresRepository::create_axis(const NewAxis& axis) {
  AxisRecord record;
  record.name = axis.name;
  record.preset = axis.preset;
  record.sample_time_s = axis.sample_time_s;
  record.inputs = axis.inputs;
  record.outputs = axis.outputs;
  record.structure = axis.structure;
  record.definition_json = axis.definition_json;
  record.id = write("create axis", [this, &record, &axis](Transaction& transaction) {
    record.stamp = Stamp{clock_(), axis.created_by};
    record.updated_at = record.stamp.created_at;
    return returned_id(transaction.exec_params(
        "INSERT INTO axes (name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, "
        "created_by, updated_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10) RETURNING id",
        record.name, record.preset, float8_text(record.sample_time_s), record.inputs, record.outputs, record.structure,
        record.definition_json, record.stamp.created_at, record.stamp.created_by, record.updated_at));
  });
  return record;
}

std::optional<AxisRecord> PostgresRepository::get_axis(Id id) {
  return read("get axis", [id](Transaction& transaction) { return find_axis(transaction, id, false); });
}

Page<AxisRecord> PostgresRepository::list_axes(const AxisQuery& query) {
  Filter filter;
  if (query.name) filter.equals("name", *query.name);
  if (query.preset) filter.equals("preset", *query.preset);
  return read("list axes", [&](Transaction& transaction) {
    return list_page<AxisRecord>(transaction, "axes", kAxisColumns, filter, query.limit, query.offset, read_axis);
  });
}

std::optional<AxisRecord> PostgresRepository::update_axis(Id id, const AxisUpdate& update) {
  if (!has_any_field(update)) return get_axis(id);
  return write("update axis", [&](Transaction& transaction) -> std::optional<AxisRecord> {
    std::optional<AxisRecord> axis = find_axis(transaction, id, true);  // FOR UPDATE: the dependents below are all there are
    if (!axis) return std::nullopt;
    if (update.require_no_history) {
      std::vector<std::string> found;
      for (const Dependent& d : kDependents) {
        if (!transaction.exec_params(d.sql, id).empty()) found.emplace_back(d.what);
      }
      if (!found.empty()) throw history_conflict(id, found);
    }
    apply_update(*axis, update, clock_());
    transaction.exec_params(
        "UPDATE axes SET name = $1, structure = $2, definition_json = $3, inputs = $4, outputs = $5, preset = $6, sample_time_s = $7, "
        "updated_at = $8 WHERE id = $9",
        axis->name, axis->structure, axis->definition_json, axis->inputs, axis->outputs, axis->preset, float8_text(axis->sample_time_s),
        axis->updated_at, id);
    return axis;
  });
}

DeleteOutcome PostgresRepository::delete_axis(Id id, bool cascade) {
  return write("delete axis", [id, cascade](Transaction& transaction) {
    // FOR UPDATE waits for the writers that hold the axis FOR KEY SHARE (a trial, a session, a
    // job being stored on it) and keeps new ones out until this transaction ends: the
    // dependents counted below are all there are.
    if (transaction.exec_params("SELECT 1 FROM axes WHERE id = $1 FOR UPDATE", id).empty()) {
      return DeleteOutcome::kNotFound;
    }
    if (!cascade) {
      for (const Dependent& d : kDependents) {
        if (!transaction.exec_params(d.sql, id).empty()) return DeleteOutcome::kHasDependents;
      }
    }
    for (const char* sql : kCascadeDeletes) transaction.exec_params(sql, id);
    return DeleteOutcome::kDeleted;
  });
}

}  // namespace fftune::storage::postgresql
