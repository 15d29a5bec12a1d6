#pragma once
/// @file
/// One connection of the PostgreSQL backend (a pqxx::connection with fftune's session settings),
/// and how libpqxx failures become StorageErrors. Internal to the backend.
///
/// Thread-safety: a Connection is used by one thread at a time (the pool hands it out
/// exclusively), like pqxx::connection itself requires.

#include <chrono>
#include <exception>
#include <memory>
#include <string>

#include <pqxx/connection>

#include "storage/postgresql/pg_url.h"
#include "storage/repository.h"

namespace fftune::storage::postgresql {

/// StorageError kind of a PostgreSQL SQLSTATE: class 08 (connection exception), 57P01…57P03
/// (server shutting down, cannot connect now), 53300 (too many connections), 55P03 (lock not
/// available: lock_timeout), 57014 (statement cancelled), 40001/40P01 (serialization failure,
/// deadlock), 25006 (read-only transaction: a standby) → kUnavailable; class 23 (integrity
/// constraint: foreign key, unique, check, not null) → kConflict; 53100 (disk full) → kFull;
/// 53200 (out of memory) → kUnavailable; XX001/XX002 (data corrupted, index corrupted) → kCorrupt;
/// anything else → kInternal.
StorageError::Kind error_kind(const std::string& sqlstate) noexcept;

/// True if the exception (from libpqxx) means the connection is gone: pqxx::broken_connection, or
/// an sql_error of SQLSTATE class 08 or 57P01…57P03. The connection must then be discarded.
bool is_connection_loss(const std::exception& error) noexcept;

/// Converts the exception being handled (call only inside a catch block) into a StorageError with
/// the message "postgresql: CONTEXT: WHAT (SQLSTATE S)": pqxx::sql_error by error_kind(),
/// pqxx::broken_connection and pqxx::in_doubt_error as kUnavailable, other pqxx::failures as
/// kInternal. A StorageError, fftune::InvalidArgument or std::invalid_argument passes unchanged.
[[noreturn]] void rethrow_as_storage_error(const std::string& context);

/// Session settings of every connection.
struct SessionSettings {
  /// How long a statement waits for a row lock (another daemon's transaction) before it fails
  /// with kUnavailable (lock_timeout).
  std::chrono::milliseconds lock_timeout{5000};
};

/// An open connection to the database of a postgresql:// URL.
class Connection {
 public:
  /// Connects and sets, for this session: lock_timeout, client_min_messages = warning (no NOTICEs
  /// on stderr), TimeZone = UTC.
  /// @throws StorageError(kUnavailable) naming the redacted URL if the server cannot be reached or
  ///         refuses the connection.
  Connection(const std::string& url, const SessionSettings& settings);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  pqxx::connection& handle() noexcept { return *connection_; }
  /// The server process of this session (pg_backend_pid()).
  int backend_pid() const;

 private:
  std::unique_ptr<pqxx::connection> connection_;
};

}  // namespace fftune::storage::postgresql
