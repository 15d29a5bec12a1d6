#pragma once
/// @file
/// Wall-clock timing shared by the bench drivers that compare fftune with its peers in one run
/// (deltaf_peer, kernels_peer).

#include <algorithm>
#include <chrono>
#include <vector>

namespace fftune::bench {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The median wall time (s) of `repetitions` (≥ 1) calls of f.
template <typename F>
double median_seconds(int repetitions, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < repetitions; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(seconds_since(start));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace fftune::bench
