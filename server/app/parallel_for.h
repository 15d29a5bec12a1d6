#pragma once
/// @file
/// A parallel_for for the core kernels that take one (core has no threads of its own; e.g.
/// DeltaFSearchSpec::parallel_for): tasks 0 … count − 1 run on `threads` std::threads, each thread
/// taking the next task not yet taken (the tasks' costs differ: a ΔF delay d whose candidates are
/// mostly unstable costs a fraction of one whose candidates are all scored), the first exception
/// rethrown after all have joined. A task that throws stops its thread only. Header-only, so
/// that the benchmarks use the same one as the daemon.
#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace fftune::server {

inline std::function<void(int, const std::function<void(int)>&)> threads_parallel_for(int threads) {
  return [threads](int count, const std::function<void(int)>& task) {
    const int n = std::clamp(threads, 1, std::max(count, 1));
    if (n == 1) {
      for (int i = 0; i < count; ++i) task(i);
      return;
    }
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
    std::vector<std::thread> pool;
    std::atomic<int> next{0};
    for (int t = 0; t < n; ++t) {
      pool.emplace_back([&, t] {
        try {
          for (int i = next++; i < count; i = next++) task(i);
        } catch (...) {
          errors[static_cast<std::size_t>(t)] = std::current_exception();
        }
      });
    }
    for (auto& th : pool) th.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  };
}

/// The machine's cores (at least 1).
inline int hardware_threads() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace fftune::server
