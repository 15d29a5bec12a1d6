#pragma once
/// @file
/// A small pool of SQLite connections to one database file. Internal to the SQLite backend.
///
/// Model: a mutex-protected free list. borrow() hands the calling thread a connection of its own
/// (an idle one, or a new one while fewer than max_connections exist, or else the first one
/// returned, waiting up to wait_timeout). A sqlite3* is therefore never used by two threads at
/// once, which is what SQLITE_OPEN_NOMUTEX requires, and each borrower keeps its prepared
/// statements. In WAL mode the borrowers' read transactions run concurrently with one writer.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

class ConnectionPool {
 public:
  /// Opens a new connection; called without the pool's lock held.
  using Factory = std::function<std::unique_ptr<Connection>()>;

  /// A borrowed connection, returned to the pool on destruction.
  class Lease {
   public:
    Lease(Lease&& other) noexcept;
    Lease& operator=(Lease&&) = delete;
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease();
    Connection& operator*() const noexcept { return *connection_; }
    Connection* operator->() const noexcept { return connection_.get(); }

   private:
    friend class ConnectionPool;
    Lease(ConnectionPool& pool, std::unique_ptr<Connection> connection) noexcept;
    ConnectionPool* pool_;
    std::unique_ptr<Connection> connection_;
  };

  /// @param first an already open connection (the one that ran the migrations), or null.
  /// @throws std::invalid_argument unless max_connections ≥ 1.
  ConnectionPool(Factory factory, int max_connections, std::chrono::milliseconds wait_timeout,
                 std::unique_ptr<Connection> first);
  /// Closes the idle connections. Every lease must have been returned before.
  ~ConnectionPool();
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  /// Thread-safe. @throws StorageError(kUnavailable) if every connection stays borrowed for
  ///         wait_timeout; whatever the factory throws.
  Lease borrow();

 private:
  void give_back(std::unique_ptr<Connection> connection) noexcept;

  Factory factory_;
  const int max_connections_;
  const std::chrono::milliseconds wait_timeout_;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<Connection>> idle_;  // guarded by mutex_
  int open_count_ = 0;                             // guarded by mutex_; idle + borrowed
};

}  // namespace fftune::storage::sqlite
