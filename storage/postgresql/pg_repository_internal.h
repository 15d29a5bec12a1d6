#pragma once
/// @file
/// Pieces shared by the files that implement PostgresRepository (one per record type).

#include <optional>
#include <pqxx/pqxx>

#include <string>
#include <type_traits>
#include <vector>

#include "storage/common/connection_pool.h"
#include "storage/common/record_checks.h"
#include "storage/postgresql/pg_connection.h"
#include "storage/postgresql/pg_repository.h"
#include "storage/sql/dialect.h"
#include "storage/postgresql/pg_values.h"

namespace fftune::storage::postgresql {

using Transaction = pqxx::transaction_base;
/// Reads: one snapshot for every statement (a page and its total agree), never a write.
using ReadTransaction = pqxx::transaction<pqxx::repeatable_read, pqxx::read_only>;

class ConnectionPool : public BasicConnectionPool<Connection> {
 public:
  using BasicConnectionPool::BasicConnectionPool;
};

template <typename Attempt>
auto PostgresRepository::with_connection(const char* what, Attempt&& attempt) {
  for (int round = 1;; ++round) {
    ConnectionPool::Lease connection = pool_->borrow();
    try {
      return attempt(*connection);
    } catch (const std::exception& error) {
      const bool in_doubt = dynamic_cast<const pqxx::in_doubt_error*>(&error) != nullptr;
      if (in_doubt || is_connection_loss(error)) {
        // The other idle connections are likely dead too (a server restart): open fresh ones.
        connection.discard();
        pool_->discard_idle();
        // Lost before COMMIT: the server rolled the transaction back, so trying again is safe.
        if (!in_doubt && round == 1) continue;
      }
      rethrow_as_storage_error(what);
    }
  }
}

template <typename Body>
auto PostgresRepository::write(const char* what, Body&& body) {
  return with_connection(what, [&body](Connection& connection) {
    pqxx::work transaction(connection.handle());
    if constexpr (std::is_void_v<decltype(body(static_cast<Transaction&>(transaction)))>) {
      body(static_cast<Transaction&>(transaction));
      transaction.commit();
    } else {
      auto result = body(static_cast<Transaction&>(transaction));
      transaction.commit();
      return result;
    }
  });
}

template <typename Body>
auto PostgresRepository::read(const char* what, Body&& body) {
  return with_connection(what, [&body](Connection& connection) {
    ReadTransaction transaction(connection.handle());
    auto result = body(static_cast<Transaction&>(transaction));
    transaction.commit();
    return result;
  });
}

/// A WHERE clause assembled from constant column names and operators, with $1 … $n placeholders
/// for the values (bound as text; the server infers each one's type from its column). The SQL text
/// never contains a value.
class Filter {
 public:
  /// Adds "column op $k" with value.
  void add(const char* column, const char* op, std::string value) {
    sql_ += sql_.empty() ? " WHERE " : " AND ";
    sql_ += column;
    sql_ += ' ';
    sql_ += op;
    sql_ += " $" + std::to_string(values_.size() + 1);
    values_.push_back(std::move(value));
  }
  void equals(const char* column, std::string value) { add(column, "=", std::move(value)); }
  void equals(const char* column, Id value) { add(column, "=", std::to_string(value)); }
  const std::string& sql() const noexcept { return sql_; }
  const std::vector<std::string>& values() const noexcept { return values_; }
  /// The next free placeholder number.
  std::size_t next() const noexcept { return values_.size() + 1; }

 private:
  std::string sql_;
  std::vector<std::string> values_;
};

/// Adds the stamp conditions (every list table has created_at and created_by).
inline void add_stamp_filter(Filter& filter, const StampFilter& stamp) {
  if (stamp.created_by) filter.equals("created_by", *stamp.created_by);
  if (stamp.created_from) filter.add("created_at", ">=", *stamp.created_from);
  if (stamp.created_before) filter.add("created_at", "<", *stamp.created_before);
}

using sql::kNewestFirst;

/// A result row as the shared readers of storage/sql/ read it (each column checked as int8,
/// float8 … check it: StorageError(kCorrupt) naming the column).
struct PgRow {
  const pqxx::row& row;
  std::int64_t int64(int column) const { return int8(row[column]); }
  double real(int column) const { return float8(row[column]); }
  std::string text(int column) const { return postgresql::text(row[column]); }
  std::optional<std::int64_t> optional_int64(int column) const { return optional_int8(row[column]); }
  std::optional<double> optional_real(int column) const { return optional_float8(row[column]); }
};

/// A storage/sql statement with PostgreSQL's placeholders ($1, $2, …). The shared statements are
/// constants: callers keep the result in a function-local static, not rewriting it per call.
inline std::string pg_sql(const char* statement) { return sql::placeholders(statement, sql::Dialect::kPostgres); }

/// "SELECT count(*) FROM table<filter>" and "SELECT columns FROM table<filter> ORDER BY order_by
/// LIMIT … OFFSET …" in the caller's (read) transaction, decoding each row with read_row(row).
/// table, columns and order_by are constants of the caller; order_by should end in id.
template <typename Record, typename ReadRow>
Page<Record> list_page(Transaction& transaction, const char* table, const char* columns, const Filter& filter,
                       int limit, int offset, ReadRow read_row, const char* order_by = kNewestFirst) {
  Page<Record> page;
  const auto values = pqxx::prepare::make_dynamic_params(filter.values());
  page.total = int8(transaction.exec_params(std::string("SELECT count(*) FROM ") + table + filter.sql(), values)[0][0]);
  const std::string sql = std::string("SELECT ") + columns + " FROM " + table + filter.sql() + " ORDER BY " + order_by +
                          " LIMIT $" + std::to_string(filter.next()) + " OFFSET $" + std::to_string(filter.next() + 1);
  for (const pqxx::row& row : transaction.exec_params(sql, values, clamp_limit(limit), clamp_offset(offset))) {
    page.items.push_back(read_row(row));
  }
  return page;
}

/// "SELECT columns FROM table WHERE id = $1" in the caller's transaction, the row decoded with
/// read_row(row), or nullopt. table and columns are constants of the caller.
template <typename Record, typename ReadRow>
std::optional<Record> find_by_id(Transaction& transaction, const char* table, const char* columns, Id id, ReadRow read_row) {
  const pqxx::result rows = transaction.exec_params(std::string("SELECT ") + columns + " FROM " + table + " WHERE id = $1", id);
  if (rows.empty()) return std::nullopt;
  return read_row(rows[0]);
}

/// Locks the row of table with this id against deletion (FOR KEY SHARE) until the transaction
/// ends, so that a check "axis N exists" still holds when the insert that relies on it commits.
/// @return false if there is no such row. (table is a constant of the caller.)
inline bool lock_existing(Transaction& transaction, const char* table, Id id) {
  return !transaction.exec_params(std::string("SELECT 1 FROM ") + table + " WHERE id = $1 FOR KEY SHARE", id).empty();
}

/// Throws StorageError(kConflict) "WHAT ID does not exist (WRITE not stored)" unless table has a
/// row with this id, which stays locked against deletion until the transaction ends.
inline void require_row(Transaction& transaction, const char* table, const char* what, Id id, const char* write) {
  if (!lock_existing(transaction, table, id)) {
    throw StorageError(StorageError::Kind::kConflict, missing_row_message(what, id, write));
  }
}

/// The id of the row an INSERT … RETURNING id answered.
inline Id returned_id(const pqxx::result& result) { return int8(result[0][0]); }

/// The checks of a learning step inside its write transaction, as SQLite's (the session row is
/// locked FOR UPDATE, so that two steps of one session queue up instead of racing).
/// @throws StorageError(kConflict) "WHAT N does not exist" / "WHAT N is at iteration M, not K";
///         fftune::InvalidArgument("trial.axis_id").
void require_step_fits_session(Transaction& transaction, const char* table, const char* what, Id session_id,
                               int expected_iteration, const NewTrial& trial);

/// Sets status, status_reason and updated_at of a session row of table. @return false if missing.
bool update_session_status(Transaction& transaction, const char* table, Id session_id, const std::string& status,
                           const std::string& reason, const std::string& updated_at);

/// Inserts a trial and its signals in the caller's transaction (pg_trials.cc); call
/// require_valid_trial first. @return the new id. @throws StorageError(kConflict) naming a missing
/// axis or reference.
Id insert_trial(Transaction& transaction, const NewTrial& trial, const std::string& created_at);

// Records by id in the caller's transaction (nullopt if there is none): the public getters and the
// history export and import (pg_history.cc) read through these. One per record type, each in the
// file of its type.
/// The axis, locked FOR UPDATE when lock is set (update_axis).
std::optional<AxisRecord> find_axis(Transaction& transaction, Id id, bool lock);
std::optional<ReferenceRecord> find_reference(Transaction& transaction, Id id, bool with_signals);
std::optional<TrialRecord> find_trial(Transaction& transaction, Id id, bool with_signals);
std::optional<IlcSessionRecord> find_ilc_session(Transaction& transaction, Id id);
/// Ascending by iteration; empty for a missing session.
std::vector<IlcIterationRecord> find_ilc_iterations(Transaction& transaction, Id session_id);
std::optional<JobRecord> find_job(Transaction& transaction, Id id);
std::optional<ControllerRecord> find_controller(Transaction& transaction, Id id);
/// Ascending by id; empty for a missing controller.
std::vector<ControllerEvaluationRecord> find_controller_evaluations(Transaction& transaction, Id controller_id);
std::optional<ControllerEvaluationRecord> find_evaluation(Transaction& transaction, Id id);
std::optional<TuningSessionRecord> find_tuning_session(Transaction& transaction, Id id);
/// Ascending by iteration; empty for a missing session.
std::vector<TuningTaskRecord> find_tuning_tasks(Transaction& transaction, Id session_id);

/// In a catch block: rethrows a lost connection as it is (with_connection tries again), anything
/// else as a StorageError prefixed with context (e.g. "trial 5, signal "e"").
[[noreturn]] void rethrow_with_context(const std::string& context);

}  // namespace fftune::storage::postgresql
