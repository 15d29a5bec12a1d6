// Model-data integrated ILC (seed 003 Theorem 2): one update by filtering (mdi_update) against
// the lifted N × N oracle (mdi_update_lifted), on the same task of a small biproper loop whose
// lifted inverse exists; then the filtering update alone on the feng-piezo preset up to 10⁵
// samples. Run: build/release/bench/mdi_bench
#include <benchmark/benchmark.h>

#include "core/ff/mdi.h"
#include "core/lti/conversions.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/triangle.h"

namespace {

using namespace fftune;

struct Task {
  StateSpace feedback;
  MdiController controller;
  TrialSignals trial;
};

// A 1 kHz plant with a NMP zero and a PI feedback (biproper, C_fb + C_ff minimum phase), a
// triangle of N samples.
Task small_task(Eigen::Index N) {
  const double T = 1e-3;
  const TimeBase tb = TimeBase::discrete(T);
  Eigen::VectorXcd zeros(2), poles(3), kz(1), kp(1);
  zeros << -1.6, 0.5;
  poles << std::polar(0.97, 0.2), std::polar(0.97, -0.2), 0.9;
  kz << 0.9;
  kp << 1.0;
  const StateSpace plant = to_state_space(Zpk(zeros, poles, 0.02, tb));
  const StateSpace feedback = to_state_space(Zpk(kz, kp, 0.05, tb));
  const double duration = static_cast<double>(N) * T;
  const Reference r = triangle_reference({duration / 3.0, 1e-3, 2, duration / 12.0, duration / 6.0 - 2 * T}, T);
  MdiController c{mdi_model_part(plant), Eigen::Vector4d(24.0, 10.0, -7.0, -8.0)};
  VirtualStage stage(VirtualStageConfig{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Constant(1, 1e-6), 3, std::nullopt});
  TrialSignals t = stage.run({r.position, c.feedforward(r.position), std::nullopt});
  return {feedback, c, t};
}

void run(benchmark::State& state, bool lifted) {
  const Task task = small_task(state.range(0));
  for (auto _ : state) {
    const MdiUpdate up = lifted ? mdi_update_lifted(task.feedback, task.controller, task.trial.r, task.trial.y, task.trial.e, MdiSettings{})
                                : mdi_update(task.feedback, task.controller, task.trial.r, task.trial.y, task.trial.e, MdiSettings{});
    benchmark::DoNotOptimize(up.theta_next.data());
  }
  state.SetComplexityN(task.trial.r.length());
}

void BM_MdiFiltered(benchmark::State& state) { run(state, false); }
void BM_MdiLifted(benchmark::State& state) { run(state, true); }

void BM_MdiFilteredPiezo(benchmark::State& state) {
  const AxisModel axis = feng_piezo();
  const double T = axis.sample_time_s;
  const Eigen::Index periods = std::max<Eigen::Index>(1, state.range(0) / 1000);
  const Reference r = triangle_reference({0.1, 2e-6, static_cast<int>(periods), 0.01, 0.03}, T);
  MdiController c{mdi_model_part(axis.plant), Eigen::VectorXd::Zero(4)};
  VirtualStage stage(axis.simulator);
  const TrialSignals t = stage.run({r.position, c.feedforward(r.position), std::nullopt});
  for (auto _ : state) {
    const MdiUpdate up = mdi_update(axis.feedback, c, t.r, t.y, t.e, MdiSettings{});
    benchmark::DoNotOptimize(up.theta_next.data());
  }
  state.SetComplexityN(r.length());
  state.counters["samples"] = static_cast<double>(r.length());
}

}  // namespace

BENCHMARK(BM_MdiFiltered)->Arg(500)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond)->Complexity();
BENCHMARK(BM_MdiLifted)->Arg(500)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNCubed);
BENCHMARK(BM_MdiFilteredPiezo)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
BENCHMARK_MAIN();
