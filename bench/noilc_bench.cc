// Norm-optimal ILC (seed 003 Theorem 1): the Riccati implementation against the lifted oracle,
// on the process sensitivity S G of the dai-double-mass loop (9 states), one update per
// iteration of the benchmark. Run: build/release/bench/noilc_bench
#include <benchmark/benchmark.h>

#include "core/ilc/noilc.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"

namespace {

using namespace fftune;

const StateSpace& process() {
  static const StateSpace sg = [] {
    const AxisModel axis = dai_double_mass();
    return loop_systems(axis.plant, axis.feedback).process_sensitivity;
  }();
  return sg;
}

void run(benchmark::State& state, bool lifted) {
  const Eigen::Index N = state.range(0);
  const Signal u(100.0 * seeded_normal(N, 1, 1), 2e-4);
  const Signal e(1e-6 * seeded_normal(N, 1, 2), 2e-4);
  const NoilcWeights w{1e6, 1e-9, 1e-8};
  for (auto _ : state) {
    Signal next = lifted ? noilc_update_lifted(process(), u, e, w) : noilc_update(process(), u, e, w);
    benchmark::DoNotOptimize(next.samples().data());
  }
  state.SetComplexityN(N);
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(N), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_NoilcRiccati(benchmark::State& state) { run(state, false); }
void BM_NoilcLifted(benchmark::State& state) { run(state, true); }

}  // namespace

BENCHMARK(BM_NoilcRiccati)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMillisecond)->Complexity();
BENCHMARK(BM_NoilcLifted)->Arg(500)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond)->Complexity();

BENCHMARK_MAIN();
