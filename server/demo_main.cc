// Core demo (until the daemon exists): runs seed 000's trajectory one on the dai-double-mass
// virtual stage with no feedforward and prints the tracking-error metrics and the loop figures.
#include <cstdio>

#include "core/lti/loop_analysis.h"
#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"

int main() {
  using namespace fftune;
  const AxisModel axis = make_preset("dai-double-mass");
  const LoopAnalysis loop = analyze_loop(axis.plant, axis.feedback, 1.0);
  std::printf("axis %s, T = %g s\n", axis.name.c_str(), axis.sample_time_s);
  std::printf("  feedback loop: crossover %.2f Hz, phase margin %.1f deg, worst gain margin %.2f dB, max|S| %.2f dB\n",
              loop.channels[0].crossover_hz(), loop.channels[0].phase_margin_deg(),
              loop.channels[0].worst_gain_margin_db(), loop.peak_sensitivity_db);
  // Seed 000 Table II, trajectory one: 60 mm, 600 mm/s, 30 m/s^2, 2000 m/s^3, 6e6 m/s^4.
  const FourthOrderProfile profile =
      plan_fourth_order({0.060, 0.600, 30.0, 2000.0, 6.0e6, 0.01, 0.05}, axis.sample_time_s);
  VirtualStage stage(axis.simulator);
  const TrialSignals trial = stage.run({profile.reference.position, Signal::zeros(0, 1, axis.sample_time_s), std::nullopt});
  const ErrorMetrics m = error_metrics(trial.e);
  std::printf("trajectory one: %lld samples, move of %.3f s, peak v %.3f m/s, a %.2f m/s^2, j %.1f m/s^3\n",
              static_cast<long long>(profile.reference.length()),
              static_cast<double>(profile.move_end_sample - profile.move_start_sample) * axis.sample_time_s,
              profile.peak_velocity, profile.peak_acceleration, profile.peak_jerk);
  std::printf("no feedforward: rms error %.3f um, max |e| %.3f um\n", m.rms(0) * 1e6, m.max_abs(0) * 1e6);
  return 0;
}
