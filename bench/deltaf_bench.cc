// The ΔF structure search of seed 000 sec. V-B (d 0…15, m 0…20, n 0…20: 7056 candidates):
// search_deltaf (one QR of every distinct column, order-recursive per (d, n)) against the
// oracle search_deltaf_independent (one QR per candidate), on the same data; then the fast
// search alone for N = 1250 … 100 000. Run: build/release/bench/deltaf_bench
//
// Data: the seed-000 pipeline on dai-double-mass — Tc-inversion ILC (6 iterations) on
// trajectory one with a 0.103 s dwell (N = 1250 samples), acc/jerk/snap fitted to it, ILC again
// on top of that basis; the residual ILC signal is the target, the planned snap the input. The
// scaling series repeats that move (target and snap tiled) to N = 1250 · k.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <functional>

#include "bench/deltaf_data.h"
#include "core/ff/deltaf.h"
#include "server/app/heap_settings.h"
#include "server/app/parallel_for.h"

namespace {

using namespace fftune;
using bench::Data;
using bench::residual;
using bench::tiled;

void report(benchmark::State& state, const DeltaFSearchResult& r, Eigen::Index N) {
  state.counters["N"] = static_cast<double>(N);
  state.counters["candidates"] = static_cast<double>(r.candidates.size());
  state.counters["stable"] = r.stable_count;
  state.counters["best_d"] = r.best.d;
  state.counters["best_m"] = r.best.m;
  state.counters["best_n"] = r.best.n;
  state.counters["candidates/s"] =
      benchmark::Counter(static_cast<double>(r.candidates.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SearchDeltaF(benchmark::State& state) {
  const Data& d = residual();
  DeltaFSearchResult r;
  for (auto _ : state) {
    r = search_deltaf(d.target, d.snap, DeltaFInput::kSnap, DeltaFSearchSpec{});
    benchmark::DoNotOptimize(r.best.output_error_rms);
  }
  report(state, r, d.target.length());
}

// The same search with its per-d tasks on both cores (the daemon's parallel_for).
void BM_SearchDeltaFTwoThreads(benchmark::State& state) {
  const Data& d = residual();
  DeltaFSearchSpec spec;
  // The time inside parallel_for, reported as the parallel share of the whole search (the rest —
  // the shared QR, the ranking, the refit of the best — runs on one core: Amdahl's bound).
  double parallel_s = 0.0;
  const auto two = server::threads_parallel_for(2);
  spec.parallel_for = [&](int count, const std::function<void(int)>& task) {
    const auto t0 = std::chrono::steady_clock::now();
    two(count, task);
    parallel_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  DeltaFSearchResult r;
  double total_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    r = search_deltaf(d.target, d.snap, DeltaFInput::kSnap, spec);
    total_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.best.output_error_rms);
  }
  report(state, r, d.target.length());
  state.counters["serial_ms"] = benchmark::Counter(1e3 * (total_s - parallel_s), benchmark::Counter::kAvgIterations);
}

void BM_SearchDeltaFIndependent(benchmark::State& state) {
  const Data& d = residual();
  DeltaFSearchResult r;
  for (auto _ : state) {
    r = search_deltaf_independent(d.target, d.snap, DeltaFInput::kSnap, DeltaFSearchSpec{});
    benchmark::DoNotOptimize(r.best.output_error_rms);
  }
  report(state, r, d.target.length());
}

void BM_SearchDeltaFScaling(benchmark::State& state) {
  const Data d = tiled(state.range(0));
  DeltaFSearchResult r;
  for (auto _ : state) {
    r = search_deltaf(d.target, d.snap, DeltaFInput::kSnap, DeltaFSearchSpec{});
    benchmark::DoNotOptimize(r.best.output_error_rms);
  }
  report(state, r, d.target.length());
  state.SetComplexityN(d.target.length());
}

}  // namespace

BENCHMARK(BM_SearchDeltaF)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SearchDeltaFTwoThreads)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SearchDeltaFIndependent)->Unit(benchmark::kMillisecond);
// N = 1250, 10 000, 100 000.
BENCHMARK(BM_SearchDeltaFScaling)->Arg(1)->Arg(8)->Arg(80)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

int main(int argc, char** argv) {
  // As fftuned (server/app/heap_settings.h): without it the search's 570 KB column matrix and its
  // QR copy are fresh mappings on every call, 1.8 ms of page faults in a 30 ms search, all of it
  // in the part that runs on one core.
  // FFTUNE_MALLOC_DEFAULT=1 measures glibc's defaults instead (an arena per thread).
  if (!std::getenv("FFTUNE_MALLOC_DEFAULT")) fftune::server::keep_large_buffers_in_the_heap();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
