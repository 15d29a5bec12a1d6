#pragma once
/// @file
/// The SQLite backend's pool of connections to one database file (storage/common/connection_pool.h).
/// Internal to the SQLite backend.
///
/// Each borrower gets a sqlite3* of its own, which is what SQLITE_OPEN_NOMUTEX requires, and keeps
/// its prepared statements. In WAL mode the borrowers' read transactions run concurrently with one
/// writer.

#include <chrono>
#include <memory>

#include "storage/common/connection_pool.h"
#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

class ConnectionPool : public BasicConnectionPool<Connection> {
 public:
  /// @param first an already open connection (the one that ran the migrations), or null.
  /// @throws std::invalid_argument unless max_connections ≥ 1.
  ConnectionPool(Factory factory, int max_connections, std::chrono::milliseconds wait_timeout,
                 std::unique_ptr<Connection> first)
      : BasicConnectionPool(std::move(factory), max_connections, wait_timeout, std::move(first), "sqlite") {}
};

}  // namespace fftune::storage::sqlite
