#pragma once
/// @file
/// Small RAII wrappers around the sqlite3 C API: a connection (sqlite3*), its prepared statements
/// (sqlite3_stmt*), and transactions. Internal to the SQLite backend.
///
/// Thread-safety: none of these types is thread-safe. A Connection and everything borrowed from it
/// is used by one thread at a time (the ConnectionPool hands it out exclusively); connections are
/// opened with SQLITE_OPEN_NOMUTEX accordingly.
///
/// Every failing sqlite3 call throws StorageError with the kind of error_kind() and a message that
/// includes sqlite3_errmsg().

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>

#include "storage/repository.h"

struct sqlite3;
struct sqlite3_stmt;

namespace fftune::storage::sqlite {

/// Maps an SQLite result code (primary or extended) to a StorageError kind:
/// BUSY/LOCKED → kUnavailable (the busy timeout has already expired when they surface),
/// CANTOPEN → kUnavailable, FULL → kFull, CORRUPT/NOTADB → kCorrupt, CONSTRAINT → kConflict,
/// anything else → kInternal.
StorageError::Kind error_kind(int result_code) noexcept;

/// Throws StorageError(error_kind(result_code)) with "sqlite: CONTEXT: ERRMSG (code N)", ERRMSG
/// from sqlite3_errmsg(db) (or sqlite3_errstr(result_code) when db is null).
[[noreturn]] void throw_sqlite_error(sqlite3* db, int result_code, std::string_view context);

/// A value bound to a `?` parameter of a dynamically assembled filter.
using BoundValue = std::variant<std::int64_t, std::string>;

/// One prepared statement. Parameters are 1-based, columns 0-based (as in the C API).
class Statement {
 public:
  /// Prepares sql (one statement) with SQLITE_PREPARE_PERSISTENT. @throws StorageError.
  Statement(sqlite3* db, std::string sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  const std::string& sql() const noexcept { return sql_; }

  void bind_int64(int index, std::int64_t value);
  void bind_double(int index, double value);
  /// The text is copied (SQLITE_TRANSIENT).
  void bind_text(int index, std::string_view value);
  /// Binds a BLOB without copying it: bytes must stay alive until the statement is reset.
  /// An empty span binds a zero-length BLOB (not NULL).
  void bind_blob(int index, std::span<const unsigned char> bytes);
  void bind_null(int index);
  void bind_optional_int64(int index, const std::optional<std::int64_t>& value);
  /// nullopt binds NULL. (SQLite stores a NaN as NULL too: callers reject NaN before.)
  void bind_optional_double(int index, const std::optional<double>& value);
  void bind_value(int index, const BoundValue& value);

  /// Steps once. @return true if a row is ready, false when the statement is done.
  bool step();
  /// Steps a statement that returns no rows (INSERT, UPDATE, DELETE) to completion.
  void run();
  /// sqlite3_reset + sqlite3_clear_bindings; never throws.
  void reset() noexcept;

  /// SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB or SQLITE_NULL.
  int column_type(int column) const;
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  /// The text, or "" for NULL.
  std::string column_text(int column) const;
  /// nullopt for NULL.
  std::optional<std::int64_t> column_optional_int64(int column) const;
  /// nullopt for NULL.
  std::optional<double> column_optional_double(int column) const;
  /// The BLOB's bytes, valid until the next step or reset. Empty for NULL or a zero-length BLOB.
  std::span<const unsigned char> column_blob(int column) const;

 private:
  friend class Connection;
  friend class StatementLease;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  bool in_use_ = false;  // borrowed through a StatementLease
};

/// A statement borrowed from a connection's cache; resets it (and clears its bindings) on
/// destruction so it is ready for the next borrower.
class StatementLease {
 public:
  StatementLease(StatementLease&& other) noexcept;
  StatementLease& operator=(StatementLease&&) = delete;
  StatementLease(const StatementLease&) = delete;
  StatementLease& operator=(const StatementLease&) = delete;
  ~StatementLease();

  Statement& operator*() const noexcept { return *statement_; }
  Statement* operator->() const noexcept { return statement_; }

 private:
  friend class Connection;
  StatementLease(Statement* cached, std::unique_ptr<Statement> owned) noexcept;
  Statement* statement_;
  std::unique_ptr<Statement> owned_;  // set when the cached statement was already in use
};

/// One open database connection with its per-connection settings and statement cache.
class Connection {
 public:
  /// Opens (creating if needed) the database file at path and sets, on this connection:
  /// extended result codes, the busy timeout, `PRAGMA foreign_keys=ON` and
  /// `PRAGMA synchronous=NORMAL`. Does not change the journal mode (see enable_wal()).
  /// @throws StorageError (kUnavailable for CANTOPEN, …). A file that is not a database is found
  ///         out by the first statement that reads it (kCorrupt), e.g. enable_wal().
  Connection(const std::string& path, std::chrono::milliseconds busy_timeout);
  /// Finalizes every cached statement, then sqlite3_close_v2.
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* handle() const noexcept { return db_; }

  /// Runs constant SQL (pragmas, BEGIN/COMMIT, migration scripts; may hold several statements).
  /// Never pass user values here: use prepare() and bind them.
  void exec(const char* sql);
  /// Switches the database file to WAL (persistent in the file).
  /// @throws StorageError(kUnavailable) if SQLite answers with another journal mode;
  ///         StorageError(kCorrupt) if the file is not a database.
  void enable_wal();
  /// A single-row, single-column query with constant SQL, as text (e.g. a pragma's value).
  std::string query_text(const char* sql);

  /// Borrows the cached prepared statement for sql, preparing it on first use.
  StatementLease prepare(const std::string& sql);

  std::int64_t last_insert_rowid() const noexcept;
  /// Rows changed by the last INSERT, UPDATE or DELETE on this connection (sqlite3_changes64).
  std::int64_t changes() const noexcept;
  /// True unless a transaction is open.
  bool autocommit() const noexcept;

 private:
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, std::unique_ptr<Statement>> statements_;
};

/// A transaction on one connection; rolls back on destruction unless committed, so an exception
/// anywhere inside leaves the database as it was.
class Transaction {
 public:
  enum class Mode {
    kRead,   ///< BEGIN (deferred): a consistent snapshot for several reads
    kWrite,  ///< BEGIN IMMEDIATE: takes the write lock up front (waiting up to the busy timeout)
  };
  Transaction(Connection& connection, Mode mode);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  /// COMMIT. @throws StorageError; the destructor then rolls back.
  void commit();

 private:
  Connection& connection_;
  bool open_ = true;
};

}  // namespace fftune::storage::sqlite
