#pragma once
/// @file
/// A small pool of database connections, shared by the backends (each instantiates it with its own
/// Connection type). Internal to storage.
///
/// Model: a mutex-protected free list. borrow() hands the calling thread a connection of its own
/// (an idle one, or a new one while fewer than max_connections exist, or else the first one
/// returned, waiting up to wait_timeout). A connection is therefore never used by two threads at
/// once. A borrower that finds its connection dead (the server restarted, an administrator killed
/// the session) discards it instead of returning it, and may drop the idle ones too: they are
/// likely dead as well, and the next borrow opens a fresh connection.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "storage/repository.h"

namespace fftune::storage {

template <typename Connection>
class BasicConnectionPool {
 public:
  /// Opens a new connection; called without the pool's lock held.
  using Factory = std::function<std::unique_ptr<Connection>()>;

  /// A borrowed connection, returned to the pool on destruction (unless discarded).
  class Lease {
   public:
    Lease(Lease&& other) noexcept : pool_(other.pool_), connection_(std::move(other.connection_)) {}
    Lease& operator=(Lease&&) = delete;
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      if (connection_) pool_->give_back(std::move(connection_));
    }
    Connection& operator*() const noexcept { return *connection_; }
    Connection* operator->() const noexcept { return connection_.get(); }
    /// Closes the connection instead of returning it (it is broken); frees its slot.
    void discard() noexcept {
      if (!connection_) return;
      connection_.reset();
      pool_->forget_one();
    }

   private:
    friend class BasicConnectionPool;
    Lease(BasicConnectionPool& pool, std::unique_ptr<Connection> connection) noexcept
        : pool_(&pool), connection_(std::move(connection)) {}
    BasicConnectionPool* pool_;
    std::unique_ptr<Connection> connection_;
  };

  /// @param label names the backend in messages ("sqlite", "postgresql").
  /// @param first an already open connection (the one that ran the migrations), or null.
  /// @throws std::invalid_argument unless max_connections ≥ 1.
  BasicConnectionPool(Factory factory, int max_connections, std::chrono::milliseconds wait_timeout,
                      std::unique_ptr<Connection> first, std::string label)
      : factory_(std::move(factory)),
        max_connections_(max_connections),
        wait_timeout_(wait_timeout),
        label_(std::move(label)) {
    if (max_connections_ < 1) {
      throw std::invalid_argument("max_connections must be >= 1, got " + std::to_string(max_connections_));
    }
    idle_.reserve(static_cast<std::size_t>(max_connections_));  // give_back() never allocates
    if (first) {
      idle_.push_back(std::move(first));
      open_count_ = 1;
    }
  }
  /// Closes the idle connections. Every lease must have been returned before.
  ~BasicConnectionPool() = default;
  BasicConnectionPool(const BasicConnectionPool&) = delete;
  BasicConnectionPool& operator=(const BasicConnectionPool&) = delete;

  /// Thread-safe. @throws StorageError(kUnavailable) if every connection stays borrowed for
  ///         wait_timeout; whatever the factory throws.
  Lease borrow() {
    std::unique_lock lock(mutex_);
    if (idle_.empty() && open_count_ >= max_connections_) {
      const bool got_one = returned_.wait_for(lock, wait_timeout_, [this] {
        return !idle_.empty() || open_count_ < max_connections_;
      });
      if (!got_one) {
        throw StorageError(StorageError::Kind::kUnavailable,
                           label_ + ": all " + std::to_string(max_connections_) + " connections stayed busy for " +
                               std::to_string(wait_timeout_.count()) + " ms");
      }
    }
    if (!idle_.empty()) {
      std::unique_ptr<Connection> connection = std::move(idle_.back());
      idle_.pop_back();
      return Lease(*this, std::move(connection));
    }
    ++open_count_;
    lock.unlock();
    try {
      return Lease(*this, factory_());
    } catch (...) {
      forget_one();
      throw;
    }
  }

  /// Closes every idle connection (after a borrower found its connection dead). Thread-safe.
  void discard_idle() noexcept {
    std::vector<std::unique_ptr<Connection>> closing;
    {
      std::lock_guard lock(mutex_);
      closing.swap(idle_);
      idle_.reserve(static_cast<std::size_t>(max_connections_));
      open_count_ -= static_cast<int>(closing.size());
    }
    returned_.notify_all();
  }

  /// Connections open now (idle and borrowed). Thread-safe.
  int open_connections() {
    std::lock_guard lock(mutex_);
    return open_count_;
  }

 private:
  void give_back(std::unique_ptr<Connection> connection) noexcept {
    {
      std::lock_guard lock(mutex_);
      idle_.push_back(std::move(connection));
    }
    returned_.notify_one();
  }
  void forget_one() noexcept {
    {
      std::lock_guard lock(mutex_);
      --open_count_;
    }
    returned_.notify_one();
  }

  Factory factory_;
  const int max_connections_;
  const std::chrono::milliseconds wait_timeout_;
  const std::string label_;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<Connection>> idle_;  // guarded by mutex_
  int open_count_ = 0;                             // guarded by mutex_; idle + borrowed
};

}  // namespace fftune::storage
