#include "storage/sqlite/connection.h"

#include <sqlite3.h>

#include <algorithm>
#include <limits>
#include <utility>

namespace fftune::storage::sqlite {

StorageError::Kind error_kind(int result_code) noexcept {
  switch (result_code & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CANTOPEN:
      return StorageError::Kind::kUnavailable;
    case SQLITE_FULL:
      return StorageError::Kind::kFull;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return StorageError::Kind::kCorrupt;
    case SQLITE_CONSTRAINT:
      return StorageError::Kind::kConflict;
    default:
      return StorageError::Kind::kInternal;
  }
}

void throw_sqlite_error(sqlite3* db, int result_code, std::string_view context) {
  const char* detail = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(result_code);
  std::string message = "sqlite: ";
  message.append(context);
  message += ": ";
  message += detail;
  message += " (code " + std::to_string(result_code) + ")";
  throw StorageError(error_kind(result_code), message);
}

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(sqlite3* db, std::string sql) : db_(db), sql_(std::move(sql)) {
  const int rc = sqlite3_prepare_v3(db_, sql_.c_str(), static_cast<int>(sql_.size() + 1), SQLITE_PREPARE_PERSISTENT,
                                    &stmt_, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    throw_sqlite_error(db_, rc, "prepare \"" + sql_ + "\"");
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

namespace {
void check_bind(sqlite3* db, int rc, int index) {
  if (rc != SQLITE_OK) throw_sqlite_error(db, rc, "bind parameter " + std::to_string(index));
}
}  // namespace

void Statement::bind_int64(int index, std::int64_t value) {
  check_bind(db_, sqlite3_bind_int64(stmt_, index, value), index);
}

void Statement::bind_double(int index, double value) { check_bind(db_, sqlite3_bind_double(stmt_, index, value), index); }

void Statement::bind_text(int index, std::string_view value) {
  check_bind(db_, sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8), index);
}

void Statement::bind_blob(int index, std::span<const unsigned char> bytes) {
  // A null pointer would bind NULL; an empty signal is a zero-length BLOB.
  if (bytes.empty()) {
    check_bind(db_, sqlite3_bind_zeroblob(stmt_, index, 0), index);
    return;
  }
  check_bind(db_, sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_STATIC), index);
}

void Statement::bind_null(int index) { check_bind(db_, sqlite3_bind_null(stmt_, index), index); }

void Statement::bind_optional_int64(int index, const std::optional<std::int64_t>& value) {
  if (value) {
    bind_int64(index, *value);
  } else {
    bind_null(index);
  }
}

void Statement::bind_optional_double(int index, const std::optional<double>& value) {
  if (value) {
    bind_double(index, *value);
  } else {
    bind_null(index);
  }
}

void Statement::bind_value(int index, const BoundValue& value) {
  if (const auto* number = std::get_if<std::int64_t>(&value)) {
    bind_int64(index, *number);
  } else {
    bind_text(index, std::get<std::string>(value));
  }
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_sqlite_error(db_, rc, "step \"" + sql_ + "\"");
}

void Statement::run() {
  if (step()) throw StorageError(StorageError::Kind::kInternal, "sqlite: statement returned a row: " + sql_);
}

void Statement::reset() noexcept {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

int Statement::column_type(int column) const { return sqlite3_column_type(stmt_, column); }

std::int64_t Statement::column_int64(int column) const { return sqlite3_column_int64(stmt_, column); }

double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::column_text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return {};
  const int bytes = sqlite3_column_bytes(stmt_, column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

std::optional<std::int64_t> Statement::column_optional_int64(int column) const {
  if (column_type(column) == SQLITE_NULL) return std::nullopt;
  return column_int64(column);
}

std::optional<double> Statement::column_optional_double(int column) const {
  if (column_type(column) == SQLITE_NULL) return std::nullopt;
  return column_double(column);
}

std::span<const unsigned char> Statement::column_blob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);  // before column_bytes, as the docs ask
  const int bytes = sqlite3_column_bytes(stmt_, column);
  if (data == nullptr || bytes <= 0) return {};
  return {static_cast<const unsigned char*>(data), static_cast<std::size_t>(bytes)};
}

// ---------------------------------------------------------------------------------------------
// StatementLease

StatementLease::StatementLease(Statement* cached, std::unique_ptr<Statement> owned) noexcept
    : statement_(owned ? owned.get() : cached), owned_(std::move(owned)) {
  if (!owned_) statement_->in_use_ = true;
}

StatementLease::StatementLease(StatementLease&& other) noexcept
    : statement_(std::exchange(other.statement_, nullptr)), owned_(std::move(other.owned_)) {}

StatementLease::~StatementLease() {
  if (statement_ == nullptr) return;
  statement_->reset();
  if (!owned_) statement_->in_use_ = false;
}

// ---------------------------------------------------------------------------------------------
// Connection

Connection::Connection(const std::string& path, std::chrono::milliseconds busy_timeout) {
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    // Take the message before closing the handle it lives in.
    std::string detail = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw StorageError(error_kind(rc), "sqlite: open \"" + path + "\": " + detail + " (code " + std::to_string(rc) + ")");
  }
  try {
    sqlite3_extended_result_codes(db_, 1);
    const auto timeout_ms = std::min<std::chrono::milliseconds::rep>(busy_timeout.count(), std::numeric_limits<int>::max());
    sqlite3_busy_timeout(db_, static_cast<int>(timeout_ms));
    exec("PRAGMA foreign_keys=ON; PRAGMA synchronous=NORMAL;");
    if (query_text("PRAGMA foreign_keys") != "1") {
      throw StorageError(StorageError::Kind::kInternal, "sqlite: foreign keys cannot be enabled on \"" + path + "\"");
    }
  } catch (...) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw;
  }
}

Connection::~Connection() {
  statements_.clear();  // finalize before closing
  sqlite3_close_v2(db_);
}

void Connection::exec(const char* sql) {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw_sqlite_error(db_, rc, std::string("exec \"") + sql + "\"");
}

std::string Connection::query_text(const char* sql) {
  Statement statement(db_, sql);
  if (!statement.step()) return {};
  return statement.column_text(0);
}

void Connection::enable_wal() {
  const std::string mode = query_text("PRAGMA journal_mode=WAL");
  if (mode != "wal") {
    throw StorageError(StorageError::Kind::kUnavailable,
                       "sqlite: the database cannot use WAL journaling (journal_mode is \"" + mode + "\")");
  }
}

StatementLease Connection::prepare(const std::string& sql) {
  auto found = statements_.find(sql);
  if (found == statements_.end()) {
    found = statements_.emplace(sql, std::make_unique<Statement>(db_, sql)).first;
  }
  Statement* cached = found->second.get();
  if (cached->in_use_) {
    // The same SQL is already borrowed further up this thread's stack: use a one-off copy.
    return StatementLease(cached, std::make_unique<Statement>(db_, sql));
  }
  return StatementLease(cached, nullptr);
}

std::int64_t Connection::last_insert_rowid() const noexcept { return sqlite3_last_insert_rowid(db_); }

std::int64_t Connection::changes() const noexcept { return sqlite3_changes64(db_); }

bool Connection::autocommit() const noexcept { return sqlite3_get_autocommit(db_) != 0; }

// ---------------------------------------------------------------------------------------------
// Transaction

Transaction::Transaction(Connection& connection, Mode mode) : connection_(connection) {
  connection_.exec(mode == Mode::kWrite ? "BEGIN IMMEDIATE" : "BEGIN");
}

Transaction::~Transaction() {
  // SQLite may already have rolled back by itself (e.g. after SQLITE_FULL); then there is nothing to do.
  if (open_ && !connection_.autocommit()) {
    sqlite3_exec(connection_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::commit() {
  connection_.exec("COMMIT");
  open_ = false;
}

}  // namespace fftune::storage::sqlite
