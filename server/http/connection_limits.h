#pragma once
/// @file
/// Bounds on the connections fftuned serves at once (docs/reliability.md "Slow clients"):
/// a pool that gives every connection a thread of its own, up to a cap, and a count of the
/// connections each peer address holds. Transport-neutral; server/http/http_server.cc wires
/// them into cpp-httplib.
///
/// cpp-httplib reads a connection with blocking calls on one thread until the connection
/// ends, so a fixed pool of N threads is held by N slow clients. The pool here starts a thread
/// whenever no idle one is left, so slow connections cost threads (about 10 µs of CPU and a
/// few pages of stack each), not the service; the cap turns a flood into quick 503s instead of
/// an unbounded number of threads.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace fftune::server {

/// A task queue that starts threads on demand. At most `max_tasks` tasks are queued or running
/// at once; threads beyond `min_threads` end after `idle_exit` without a task.
/// Thread-safety: every method is safe to call from any thread.
class ConnectionPool {
 public:
  /// @throws std::invalid_argument if max_tasks is 0 or min_threads > max_tasks.
  ConnectionPool(std::size_t min_threads, std::size_t max_tasks, std::chrono::milliseconds idle_exit = std::chrono::seconds(30));
  /// shutdown().
  ~ConnectionPool();
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  /// Queues `task` for a pool thread, starting one if no thread is idle. A task that throws is
  /// swallowed (its thread lives on). @return false, and `task` is not run, when `max_tasks`
  /// tasks are already queued or running, or after shutdown().
  bool try_submit(std::function<void()> task);
  /// Takes no more tasks, runs the queued ones, waits for all and joins every thread.
  void shutdown();

  std::size_t threads() const;  ///< threads alive now
  std::size_t pending() const;  ///< tasks queued or running now
  std::size_t max_tasks() const { return max_tasks_; }

 private:
  void run(std::list<std::thread>::iterator self);

  const std::size_t min_threads_;
  const std::size_t max_tasks_;
  const std::chrono::milliseconds idle_exit_;
  mutable std::mutex mutex_;
  std::condition_variable work_;                // signalled on a new task or on shutdown
  std::condition_variable exited_;              // signalled when a thread leaves threads_
  std::deque<std::function<void()>> tasks_;     // guarded by mutex_
  std::list<std::thread> threads_;              // guarded by mutex_: threads alive
  std::vector<std::thread> finished_;           // guarded by mutex_: ended, not yet joined
  std::size_t idle_ = 0;                        // guarded by mutex_: threads alive and not running a task (waiting or still starting)
  std::size_t running_ = 0;                     // guarded by mutex_: tasks being run
  bool stopping_ = false;                       // guarded by mutex_
};

/// The number of connections each peer address holds, with a limit per address.
/// Thread-safety: every method is safe to call from any thread.
class PeerConnections {
 public:
  /// One connection counted against its address; released when destroyed. Move-only.
  class Lease {
   public:
    Lease(Lease&& other) noexcept : owner_(other.owner_), address_(std::move(other.address_)) { other.owner_ = nullptr; }
    Lease& operator=(Lease&&) = delete;
    Lease(const Lease&) = delete;
    ~Lease();

   private:
    friend class PeerConnections;
    Lease(PeerConnections* owner, std::string address) : owner_(owner), address_(std::move(address)) {}
    PeerConnections* owner_;
    std::string address_;
  };

  /// @param limit_per_peer connections one address may hold at once; 0: no limit.
  explicit PeerConnections(std::size_t limit_per_peer) : limit_(limit_per_peer) {}

  /// A lease for one more connection from `address`, or nullopt if it holds the limit already.
  std::optional<Lease> try_acquire(const std::string& address);
  /// Connections `address` holds now.
  std::size_t count(const std::string& address) const;
  std::size_t limit() const { return limit_; }

 private:
  void release(const std::string& address);
  const std::size_t limit_;
  mutable std::mutex mutex_;
  std::map<std::string, std::size_t> open_;  // guarded by mutex_: addresses with ≥ 1 connection
};

}  // namespace fftune::server
