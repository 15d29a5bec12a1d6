// The linear-in-N kernels issue 8 names, each at N = 10³ … 10⁶ (Google Benchmark, one core):
// causal filtering of a 10th-order system (transfer function and state space), the stable
// inversion of a 10th-order plant with a non-minimum-phase zero pair (causal + anticausal
// parts), and the Wigner–Ville distribution of an error (N_W = 128). And a model's frequency
// response at 500 frequencies against its order n (the axis page's loop analysis and Bode plot):
// one dense LU per frequency (StateSpace::evaluate, the oracle) against one Hessenberg reduction
// and O(n²) per frequency (FrequencyEvaluator).
// Run: build/release/bench/kernels_bench
#include <benchmark/benchmark.h>

#include "server/app/heap_settings.h"

#include <cmath>
#include <cstdlib>

#include "bench/kernels_data.h"
#include "core/ilc/wigner_ville.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/conversions.h"
#include "core/lti/frequency_evaluator.h"
#include "core/lti/interconnect.h"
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

/// A stable n-state SISO model: n/2 lightly damped resonances in series, each (1 − 2r cos θ + r²) /
/// (z² − 2r cos θ z + r²) at T = 0.2 ms.
StateSpace resonant_chain(int n) {
  const TimeBase tb = TimeBase::discrete(2e-4);
  StateSpace sys = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), tb);
  for (int i = 0; i < n / 2; ++i) {
    const double r = 0.995, theta = 0.01 + 2.0 * i / n;
    const double c = -2.0 * r * std::cos(theta);
    sys = series(sys, to_state_space(TransferFunction::discrete(Eigen::VectorXd::Constant(1, 1.0 + c + r * r), Eigen::Vector3d(1.0, c, r * r), 2e-4)));
  }
  return sys;
}

Eigen::VectorXd bode_grid() { return Eigen::VectorXd::LinSpaced(500, 1.0, 2400.0); }

void BM_FrequencyResponseDenseLu(benchmark::State& state) {
  const StateSpace sys = resonant_chain(static_cast<int>(state.range(0)));
  const Eigen::VectorXd f = bode_grid();
  for (auto _ : state) {
    for (Eigen::Index i = 0; i < f.size(); ++i) benchmark::DoNotOptimize(sys.evaluate(sys.time_base().frequency_point(f(i)))(0, 0));
  }
  state.SetComplexityN(state.range(0));
}

void BM_FrequencyResponseHessenberg(benchmark::State& state) {
  const StateSpace sys = resonant_chain(static_cast<int>(state.range(0)));
  const Eigen::VectorXd f = bode_grid();
  for (auto _ : state) {
    const FrequencyEvaluator g(sys);
    for (Eigen::Index i = 0; i < f.size(); ++i) benchmark::DoNotOptimize(g.at_frequency(f(i))(0, 0));
  }
  state.SetComplexityN(state.range(0));
}

}  // namespace

BENCHMARK(BM_FrequencyResponseDenseLu)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNCubed);
BENCHMARK(BM_FrequencyResponseHessenberg)->Arg(10)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNSquared);
BENCHMARK(BM_FilterTransferFunction)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_FilterStateSpace)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_StableInversion)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK(BM_WignerVille)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

int main(int argc, char** argv) {
  // As fftuned does (server/main.cc): buffers up to 64 MiB from the heap, 128 MiB kept mapped —
  // without it each 8 MB buffer of a 10⁶-sample run is a fresh mapping whose page faults dominate
  // on a virtual machine. FFTUNE_MALLOC_DEFAULT=1 measures glibc's defaults instead.
  if (!std::getenv("FFTUNE_MALLOC_DEFAULT")) fftune::server::keep_large_buffers_in_the_heap();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
