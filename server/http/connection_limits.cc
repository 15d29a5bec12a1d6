#include "server/http/connection_limits.h"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <system_error>

namespace fftune::server {

ConnectionPool::ConnectionPool(std::size_t min_threads, std::size_t max_tasks, std::chrono::milliseconds idle_exit)
    : min_threads_(min_threads), max_tasks_(max_tasks), idle_exit_(idle_exit) {
  if (max_tasks_ == 0 || min_threads_ > max_tasks_) {
    throw std::invalid_argument("connection pool: need 0 < max tasks (" + std::to_string(max_tasks) + ") and min threads (" +
                                std::to_string(min_threads) + ") ≤ max tasks");
  }
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < min_threads_; ++i) {
    auto self = threads_.emplace(threads_.end());
    *self = std::thread([this, self] { run(self); });  // run() takes mutex_ before it reads *self
    ++idle_;
  }
}

ConnectionPool::~ConnectionPool() { shutdown(); }

bool ConnectionPool::try_submit(std::function<void()> task) {
  std::vector<std::thread> ended;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || tasks_.size() + running_ >= max_tasks_) return false;
    tasks_.push_back(std::move(task));
    // A thread counts as idle from its start until it takes a task (a thread still starting, or
    // woken by an earlier submit, will take one), so compare with every queued task, not just
    // this one: exactly one thread per task beyond the idle ones, never more.
    if (idle_ < tasks_.size()) {
      auto self = threads_.emplace(threads_.end());
      try {
        *self = std::thread([this, self] { run(self); });
        ++idle_;
      } catch (const std::system_error& e) {
        // Out of threads: the task waits for a running thread to take it.
        threads_.erase(self);
        spdlog::warn("cannot start a connection thread ({}); {} thread(s) serve {} connection(s)", e.what(), threads_.size(),
                     tasks_.size() + running_);
      }
    }
    ended.swap(finished_);
  }
  work_.notify_one();
  for (std::thread& t : ended) t.join();
  return true;
}

void ConnectionPool::run(std::list<std::thread>::iterator self) {
  std::unique_lock lock(mutex_);
  // Counted in idle_ since it was started (constructor, try_submit) until it exits, except while
  // it runs a task.
  for (;;) {
    if (!tasks_.empty()) {
      std::function<void()> task = std::move(tasks_.front());
      tasks_.pop_front();
      --idle_;
      ++running_;
      lock.unlock();
      try {
        task();
      } catch (const std::exception& e) {
        spdlog::error("a connection task threw: {}", e.what());
      } catch (...) {
        spdlog::error("a connection task threw a non-exception");
      }
      task = nullptr;  // its captures are released outside the lock
      lock.lock();
      --running_;
      ++idle_;
      continue;
    }
    if (stopping_) break;
    const bool woken = work_.wait_for(lock, idle_exit_, [this] { return !tasks_.empty() || stopping_; });
    if (!woken && threads_.size() > min_threads_) break;
  }
  --idle_;
  finished_.push_back(std::move(*self));
  threads_.erase(self);
  exited_.notify_all();
}

void ConnectionPool::shutdown() {
  std::vector<std::thread> ended;
  {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    work_.notify_all();
    exited_.wait(lock, [this] { return threads_.empty(); });
    ended.swap(finished_);
  }
  for (std::thread& t : ended) t.join();
}

std::size_t ConnectionPool::threads() const {
  std::lock_guard lock(mutex_);
  return threads_.size();
}

std::size_t ConnectionPool::pending() const {
  std::lock_guard lock(mutex_);
  return tasks_.size() + running_;
}

PeerConnections::Lease::~Lease() {
  if (owner_ != nullptr) owner_->release(address_);
}

std::optional<PeerConnections::Lease> PeerConnections::try_acquire(const std::string& address) {
  std::lock_guard lock(mutex_);
  std::size_t& n = open_[address];
  if (limit_ > 0 && n >= limit_) return std::nullopt;
  ++n;
  return Lease(this, address);
}

std::size_t PeerConnections::count(const std::string& address) const {
  std::lock_guard lock(mutex_);
  const auto it = open_.find(address);
  return it == open_.end() ? 0 : it->second;
}

void PeerConnections::release(const std::string& address) {
  std::lock_guard lock(mutex_);
  const auto it = open_.find(address);
  if (it == open_.end()) return;
  if (--it->second == 0) open_.erase(it);
}

}  // namespace fftune::server
