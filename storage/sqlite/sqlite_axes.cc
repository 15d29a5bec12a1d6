// SqliteRepository: axes.
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

namespace {

constexpr const char* kAxisColumns =
    "id, name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, updated_at";

AxisRecord read_axis(const Statement& row) {
  AxisRecord axis;
  axis.id = row.column_int64(0);
  axis.name = row.column_text(1);
  axis.preset = row.column_text(2);
  axis.sample_time_s = row.column_double(3);
  axis.inputs = static_cast<int>(row.column_int64(4));
  axis.outputs = static_cast<int>(row.column_int64(5));
  axis.structure = row.column_text(6);
  axis.definition_json = row.column_text(7);
  axis.stamp.created_at = row.column_text(8);
  axis.stamp.created_by = row.column_text(9);
  axis.updated_at = row.column_text(10);
  return axis;
}

// What refers to an axis (and blocks delete_axis without cascade), one query per table.
struct Dependent {
  const char* sql;
  const char* what;
};
constexpr Dependent kDependents[] = {
    {"SELECT 1 FROM trials WHERE axis_id = ? LIMIT 1", "trials"},
    {"SELECT 1 FROM ilc_sessions WHERE axis_id = ? LIMIT 1", "ILC sessions"},
    {"SELECT 1 FROM jobs WHERE axis_id = ? LIMIT 1", "jobs"},
    {"SELECT 1 FROM controllers WHERE axis_id = ? LIMIT 1", "controllers"},
    {"SELECT 1 FROM tuning_sessions WHERE axis_id = ? LIMIT 1", "tuning sessions"},
};
// delete_axis with cascade, in this order (foreign keys without ON DELETE action:
// ilc_iterations.trial_id and tuning_tasks.trial_id → trials, so both kinds of session go before the
// trials; the controllers' job_id and their evaluations' trial_id and job_id would be SET NULL if
// their jobs and trials went first, needless writes on rows about to go).
constexpr const char* kCascadeDeletes[] = {
    "DELETE FROM controllers WHERE axis_id = ?",
    "DELETE FROM ilc_sessions WHERE axis_id = ?",
    "DELETE FROM tuning_sessions WHERE axis_id = ?",
    "DELETE FROM jobs WHERE axis_id = ?",
    "DELETE FROM trials WHERE axis_id = ?",
    "DELETE FROM axes WHERE id = ?",
};

/// What refers to the axis: "trials", "ILC sessions", … (empty: nothing).
std::vector<std::string> dependents(Connection& connection, Id axis_id) {
  std::vector<std::string> out;
  for (const Dependent& d : kDependents) {
    auto query = connection.prepare(d.sql);
    query->bind_int64(1, axis_id);
    if (query->step()) out.emplace_back(d.what);
  }
  return out;
}

bool has_dependents(Connection& connection, Id axis_id) { return !dependents(connection, axis_id).empty(); }


}  // namespace

std::optional<AxisRecord> find_axis(Connection& connection, Id id) {
  auto select = connection.prepare(std::string("SELECT ") + kAxisColumns + " FROM axes WHERE id = ?");
  select->bind_int64(1, id);
  if (!select->step()) return std::nullopt;
  return read_axis(*select);
}

AxisRecord SqliteRepository::create_axis(const NewAxis& axis) {
  AxisRecord record;
  record.name = axis.name;
  record.preset = axis.preset;
  record.sample_time_s = axis.sample_time_s;
  record.inputs = axis.inputs;
  record.outputs = axis.outputs;
  record.structure = axis.structure;
  record.definition_json = axis.definition_json;
  record.id = write([this, &record, &axis](Connection& connection) {
    // Stamped under the write lock, so that created_at never decreases as ids increase.
    record.stamp = Stamp{clock_(), axis.created_by};
    record.updated_at = record.stamp.created_at;
    auto insert = connection.prepare(
        "INSERT INTO axes (name, preset, sample_time_s, inputs, outputs, structure, definition_json, created_at, "
        "created_by, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert->bind_text(1, record.name);
    insert->bind_text(2, record.preset);
    insert->bind_double(3, record.sample_time_s);
    insert->bind_int64(4, record.inputs);
    insert->bind_int64(5, record.outputs);
    insert->bind_text(6, record.structure);
    insert->bind_text(7, record.definition_json);
    insert->bind_text(8, record.stamp.created_at);
    insert->bind_text(9, record.stamp.created_by);
    insert->bind_text(10, record.updated_at);
    insert->run();
    return connection.last_insert_rowid();
  });
  return record;
}

std::optional<AxisRecord> SqliteRepository::get_axis(Id id) {
  return read([id](Connection& connection) { return find_axis(connection, id); });
}

Page<AxisRecord> SqliteRepository::list_axes(const AxisQuery& query) {
  Filter filter;
  if (query.name) filter.add("name = ?", *query.name);
  if (query.preset) filter.add("preset = ?", *query.preset);
  return read([&](Connection& connection) {
    return list_page<AxisRecord>(connection, "axes", kAxisColumns, filter, query.limit, query.offset, read_axis);
  });
}

std::optional<AxisRecord> SqliteRepository::update_axis(Id id, const AxisUpdate& update) {
  if (!has_any_field(update)) return get_axis(id);
  return write([&](Connection& connection) -> std::optional<AxisRecord> {
    std::optional<AxisRecord> axis = find_axis(connection, id);
    if (!axis) return std::nullopt;
    if (update.require_no_history) {
      if (const std::vector<std::string> found = dependents(connection, id); !found.empty()) throw history_conflict(id, found);
    }
    apply_update(*axis, update, clock_());
    auto store = connection.prepare(
        "UPDATE axes SET name = ?, structure = ?, definition_json = ?, inputs = ?, outputs = ?, preset = ?, sample_time_s = ?, "
        "updated_at = ? WHERE id = ?");
    store->bind_text(1, axis->name);
    store->bind_text(2, axis->structure);
    store->bind_text(3, axis->definition_json);
    store->bind_int64(4, axis->inputs);
    store->bind_int64(5, axis->outputs);
    store->bind_text(6, axis->preset);
    store->bind_double(7, axis->sample_time_s);
    store->bind_text(8, axis->updated_at);
    store->bind_int64(9, id);
    store->run();
    return axis;
  });
}

DeleteOutcome SqliteRepository::delete_axis(Id id, bool cascade) {
  return write([id, cascade](Connection& connection) {
    if (!row_exists(connection, "axes", id)) return DeleteOutcome::kNotFound;
    if (!cascade && has_dependents(connection, id)) return DeleteOutcome::kHasDependents;
    // Controllers first (their signals and evaluations cascade). ILC and tuning sessions before
    // trials: their iterations and tasks (ON DELETE CASCADE) reference the trials. Then the jobs
    // (their signals cascade; other axes' controllers and evaluations that point at them get
    // NULL), the trials (their signals cascade; evaluations that point at them get NULL) and the
    // axis.
    for (const char* sql : kCascadeDeletes) {
      auto remove = connection.prepare(sql);
      remove->bind_int64(1, id);
      remove->run();
    }
    return DeleteOutcome::kDeleted;
  });
}

}  // namespace fftune::storage::sqlite
