#include "storage/sqlite/connection_pool.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace fftune::storage::sqlite {

ConnectionPool::Lease::Lease(ConnectionPool& pool, std::unique_ptr<Connection> connection) noexcept
    : pool_(&pool), connection_(std::move(connection)) {}

ConnectionPool::Lease::Lease(Lease&& other) noexcept
    : pool_(other.pool_), connection_(std::move(other.connection_)) {}

ConnectionPool::Lease::~Lease() {
  if (connection_) pool_->give_back(std::move(connection_));
}

ConnectionPool::ConnectionPool(Factory factory, int max_connections, std::chrono::milliseconds wait_timeout,
                               std::unique_ptr<Connection> first)
    : factory_(std::move(factory)), max_connections_(max_connections), wait_timeout_(wait_timeout) {
  if (max_connections_ < 1) {
    throw std::invalid_argument("max_connections must be >= 1, got " + std::to_string(max_connections_));
  }
  idle_.reserve(static_cast<std::size_t>(max_connections_));  // give_back() never allocates
  if (first) {
    idle_.push_back(std::move(first));
    open_count_ = 1;
  }
}

ConnectionPool::~ConnectionPool() = default;

ConnectionPool::Lease ConnectionPool::borrow() {
  std::unique_lock lock(mutex_);
  if (idle_.empty() && open_count_ >= max_connections_) {
    const bool got_one = returned_.wait_for(lock, wait_timeout_, [this] {
      return !idle_.empty() || open_count_ < max_connections_;
    });
    if (!got_one) {
      throw StorageError(StorageError::Kind::kUnavailable,
                         "sqlite: all " + std::to_string(max_connections_) + " connections stayed busy for " +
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
    lock.lock();
    --open_count_;
    lock.unlock();
    returned_.notify_one();
    throw;
  }
}

void ConnectionPool::give_back(std::unique_ptr<Connection> connection) noexcept {
  {
    std::lock_guard lock(mutex_);
    idle_.push_back(std::move(connection));
  }
  returned_.notify_one();
}

}  // namespace fftune::storage::sqlite
