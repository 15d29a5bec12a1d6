#pragma once
/// @file
/// Pieces shared by the files that implement SqliteRepository (one per record type).

#include <algorithm>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "storage/common/record_checks.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/connection_pool.h"
#include "storage/sqlite/sqlite_repository.h"
#include "storage/sql/dialect.h"

namespace fftune::storage::sqlite {

template <typename Body>
auto SqliteRepository::write(Body&& body) {
  ConnectionPool::Lease connection = pool_->borrow();
  std::lock_guard lock(write_mutex_);
  Transaction transaction(*connection, Transaction::Mode::kWrite);
  if constexpr (std::is_void_v<decltype(body(*connection))>) {
    body(*connection);
    transaction.commit();
  } else {
    auto result = body(*connection);
    transaction.commit();
    return result;
  }
}

template <typename Body>
auto SqliteRepository::read(Body&& body) {
  ConnectionPool::Lease connection = pool_->borrow();
  Transaction transaction(*connection, Transaction::Mode::kRead);
  auto result = body(*connection);
  transaction.commit();
  return result;
}

/// A WHERE clause assembled from constant conditions ("axis_id = ?") and bound values; the SQL
/// text never contains a value.
class Filter {
 public:
  void add(const char* condition, BoundValue value) {
    sql_ += sql_.empty() ? " WHERE " : " AND ";
    sql_ += condition;
    values_.push_back(std::move(value));
  }
  const std::string& sql() const noexcept { return sql_; }
  /// Binds the values to parameters 1 … n. @return n.
  int bind(Statement& statement) const {
    int index = 0;
    for (const BoundValue& value : values_) statement.bind_value(++index, value);
    return index;
  }

 private:
  std::string sql_;
  std::vector<BoundValue> values_;
};

/// Adds the stamp conditions (every list table has created_at and created_by).
inline void add_stamp_filter(Filter& filter, const StampFilter& stamp) {
  if (stamp.created_by) filter.add("created_by = ?", *stamp.created_by);
  if (stamp.created_from) filter.add("created_at >= ?", *stamp.created_from);
  if (stamp.created_before) filter.add("created_at < ?", *stamp.created_before);
}

using sql::kNewestFirst;

/// A result row as the shared readers of storage/sql/ read it.
struct StatementRow {
  const Statement& statement;
  std::int64_t int64(int column) const { return statement.column_int64(column); }
  double real(int column) const { return statement.column_double(column); }
  std::string text(int column) const { return statement.column_text(column); }
  std::optional<std::int64_t> optional_int64(int column) const { return statement.column_optional_int64(column); }
  std::optional<double> optional_real(int column) const { return statement.column_optional_double(column); }
};

/// Runs "SELECT count(*) FROM table<filter>" and "SELECT columns FROM table<filter> ORDER BY
/// order_by LIMIT ? OFFSET ?", decoding each row with read_row(Statement&). table, columns and
/// order_by are constants of the caller; order_by should end in a unique key (id) so that pages
/// do not overlap.
template <typename Record, typename ReadRow>
Page<Record> list_page(Connection& connection, const char* table, const char* columns, const Filter& filter, int limit,
                       int offset, ReadRow read_row, const char* order_by = kNewestFirst) {
  Page<Record> page;
  {
    auto count = connection.prepare(std::string("SELECT count(*) FROM ") + table + filter.sql());
    filter.bind(*count);
    count->step();
    page.total = count->column_int64(0);
  }
  auto select = connection.prepare(std::string("SELECT ") + columns + " FROM " + table + filter.sql() +
                                    " ORDER BY " + order_by + " LIMIT ? OFFSET ?");
  const int bound = filter.bind(*select);
  select->bind_int64(bound + 1, clamp_limit(limit));
  select->bind_int64(bound + 2, clamp_offset(offset));
  while (select->step()) page.items.push_back(read_row(*select));
  return page;
}

/// True if table has a row with this id (table is a constant of the caller).
inline bool row_exists(Connection& connection, const char* table, Id id) {
  auto query = connection.prepare(std::string("SELECT 1 FROM ") + table + " WHERE id = ?");
  query->bind_int64(1, id);
  return query->step();
}

/// Throws StorageError(kConflict) "WHAT ID does not exist (WRITE not stored)" unless table has a
/// row with this id (table, what and write are constants of the caller, e.g. "axes", "axis",
/// "trial"). Checked before an insert for a message that names the id; the foreign keys would
/// refuse as well.
inline void require_row(Connection& connection, const char* table, const char* what, Id id, const char* write) {
  if (!row_exists(connection, table, id)) throw StorageError(StorageError::Kind::kConflict, missing_row_message(what, id, write));
}

/// The checks of a learning step (record_ilc_step, record_tuning_step) inside its write
/// transaction: the session — a row of table (ilc_sessions, tuning_sessions), called what in
/// messages ("ILC session") — exists and is at expected_iteration, and trial is on the session's
/// axis (delete_axis relies on that: the step rows reference their trials without an ON DELETE
/// action, so an axis's trials are only ever held by sessions of the same axis).
/// @throws StorageError(kConflict) "WHAT N does not exist", or "WHAT N is at iteration M, not K"
///         (another step got there first); fftune::InvalidArgument("trial.axis_id").
void require_step_fits_session(Connection& connection, const char* table, const char* what, Id session_id,
                               int expected_iteration, const NewTrial& trial);

/// Sets status, status_reason and updated_at of the session session_id in table (ilc_sessions,
/// tuning_sessions), inside the caller's write transaction. @return false if there is no such row.
bool update_session_status(Connection& connection, const char* table, Id session_id, const std::string& status,
                           const std::string& reason, const std::string& updated_at);

// Records by id in the caller's transaction (nullopt if there is none): the public getters and the
// history export and import (sqlite_history.cc) read through these. One per record type, each in
// the file of its type.
std::optional<AxisRecord> find_axis(Connection& connection, Id id);
std::optional<ReferenceRecord> find_reference(Connection& connection, Id id, bool with_signals);
std::optional<TrialRecord> find_trial(Connection& connection, Id id, bool with_signals);
std::optional<IlcSessionRecord> find_ilc_session(Connection& connection, Id id);
/// Ascending by iteration; empty for a missing session.
std::vector<IlcIterationRecord> find_ilc_iterations(Connection& connection, Id session_id);
std::optional<JobRecord> find_job(Connection& connection, Id id);
std::optional<ControllerRecord> find_controller(Connection& connection, Id id);
/// Ascending by id; empty for a missing controller.
std::vector<ControllerEvaluationRecord> find_controller_evaluations(Connection& connection, Id controller_id);
std::optional<ControllerEvaluationRecord> find_evaluation(Connection& connection, Id id);
std::optional<TuningSessionRecord> find_tuning_session(Connection& connection, Id id);
/// Ascending by iteration; empty for a missing session.
std::vector<TuningTaskRecord> find_tuning_tasks(Connection& connection, Id session_id);

/// Inserts a trial (its row and its signals) inside the caller's write transaction, stamped
/// created_at; create_trial, record_ilc_step and record_tuning_step store trials through this. Call
/// require_valid_trial (storage/common/record_checks.h) first.
/// @return the new trial's id.
/// @throws StorageError(kConflict) naming the id if the axis or the reference does not exist.
Id insert_trial(Connection& connection, const NewTrial& trial, const std::string& created_at);

}  // namespace fftune::storage::sqlite
