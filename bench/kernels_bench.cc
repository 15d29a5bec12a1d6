// The linear-in-N kernels issue 8 names, each at N = 10³ … 10⁶ (Google Benchmark, one core):
// causal filtering of a 10th-order system (transfer function and state space), the stable
// inversion of a 10th-order plant with a non-minimum-phase zero pair (causal + anticausal
// parts), and the Wigner–Ville distribution of an error (N_W = 128).
// Run: build/release/bench/kernels_bench
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <cmath>
#include <cstdlib>

#include "bench/kernels_data.h"
#include "core/ilc/wigner_ville.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/conversions.h"
#include "core/lti/zpk.h"
#include "core/signal/filter.h"
#include "core/signal/signal.h"

namespace {

using namespace fftune;

const Zpk& plant() { return bench::kernel_plant(); }
Signal input(Eigen::Index N) { return bench::kernel_input(N); }

void BM_FilterTransferFunction(benchmark::State& state) {
  const TransferFunction tf = to_transfer_function(plant());
  const Signal u = input(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(filter_causal(tf, u).samples().data());
  state.SetComplexityN(state.range(0));
}

void BM_FilterStateSpace(benchmark::State& state) {
  const StateSpace ss = to_state_space(plant());
  const Signal u = input(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(filter_causal(ss, u).samples().data());
  state.SetComplexityN(state.range(0));
}

void BM_StableInversion(benchmark::State& state) {
  const StableInverse inv = stable_inverse(to_state_space(plant()));
  const Signal theta = input(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(apply_stable_inverse(inv, theta).samples().data());
  state.counters["unstable_modes"] = inv.unstable_modes;
  state.SetComplexityN(state.range(0));
}

void BM_WignerVille(benchmark::State& state) {
  const Signal e = input(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(wigner_ville(e, 128).values.data());
  state.SetComplexityN(state.range(0));
}

}  // namespace

BENCHMARK(BM_FilterTransferFunction)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_FilterStateSpace)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_StableInversion)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_WignerVille)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

int main(int argc, char** argv) {
  // As fftuned does (server/main.cc): buffers up to 64 MiB from the heap, 128 MiB kept mapped —
  // without it each 8 MB buffer of a 10⁶-sample run is a fresh mapping whose page faults dominate
  // on a virtual machine. FFTUNE_MALLOC_DEFAULT=1 measures glibc's defaults instead.
  if (!std::getenv("FFTUNE_MALLOC_DEFAULT")) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
