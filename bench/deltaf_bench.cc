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

#include "core/ff/basis.h"
#include "core/ff/deltaf.h"
#include "core/ff/least_squares.h"
#include "core/ilc/learner.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "server/app/parallel_for.h"

namespace {

using namespace fftune;

constexpr double kT = 2e-4;

struct Data {
  Signal target = Signal::zeros(0, 1, kT);
  Signal snap = Signal::zeros(0, 1, kT);
};

const Data& residual() {
  static const Data data = [] {
    const AxisModel axis = dai_double_mass();
    const Reference r = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.103}, kT).reference;
    IlcSettings s;
    s.algorithm = IlcAlgorithm::kTcInversion;
    s.max_iterations = 6;
    s.convergence_tolerance = 1e-4;
    VirtualStage stage(axis.simulator);
    IlcLearner first(axis, r, s);
    run_ilc(first, stage, 6);
    const Eigen::MatrixXd Phi = basis_regressor(r, BasisSpec{}, 0);
    const LeastSquaresFit fit = least_squares(Phi, first.learned().channel(0), {"acceleration", "jerk", "snap"}, "reference");
    IlcLearner second(axis, r, s, Signal(Phi * fit.coefficients, kT));
    run_ilc(second, stage, 6);
    return Data{second.learned(), r.snap};
  }();
  return data;
}

Data tiled(Eigen::Index copies) {
  const Data& one = residual();
  const Eigen::Index n = one.target.length();
  Eigen::VectorXd t(n * copies), x(n * copies);
  for (Eigen::Index k = 0; k < copies; ++k) {
    t.segment(k * n, n) = one.target.channel(0);
    x.segment(k * n, n) = one.snap.channel(0);
  }
  return Data{Signal(t, kT), Signal(x, kT)};
}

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
  spec.parallel_for = server::threads_parallel_for(2);
  DeltaFSearchResult r;
  for (auto _ : state) {
    r = search_deltaf(d.target, d.snap, DeltaFInput::kSnap, spec);
    benchmark::DoNotOptimize(r.best.output_error_rms);
  }
  report(state, r, d.target.length());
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

BENCHMARK_MAIN();
