#include "server/jobs/job_cost.h"

#include <cmath>

#include "core/common/format.h"
#include "server/http/problem.h"
#include "server/jobs/job_support.h"

namespace fftune::server {
namespace {

std::string mib(double bytes) { return format_number(std::ceil(bytes / (1 << 20))) + " MiB"; }

std::string duration(double seconds) {
  if (seconds < 120) return format_number(std::ceil(seconds)) + " s";
  if (seconds < 7200) return format_number(std::ceil(seconds / 60)) + " min";
  return format_number(std::ceil(seconds / 3600)) + " h";
}

}  // namespace

Json JobCost::to_json() const { return {{"bytes", std::ceil(bytes)}, {"seconds", seconds}, {"basis", basis}}; }

void require_within_budget(const JobCost& cost, const JobBudget& budget, const std::string& kind) {
  if (cost.bytes > static_cast<double>(budget.max_bytes)) {
    throw ApiError::unprocessable("this " + kind + " job would need about " + mib(cost.bytes) + " of memory (" + cost.basis +
                                      "); this fftuned allows " + mib(static_cast<double>(budget.max_bytes)) +
                                      " per job (fftuned serve --job-memory-mb): make it smaller",
                                  cost.field);
  }
  if (cost.seconds > budget.max_seconds) {
    throw ApiError::unprocessable("this " + kind + " job would run for about " + duration(cost.seconds) + " (" + cost.basis +
                                      "); this fftuned allows " + duration(budget.max_seconds) +
                                      " per job (fftuned serve --job-time-limit-s): make it smaller",
                                  cost.field);
  }
}

JobShape job_shape(App& app, std::int64_t axis_id, std::int64_t reference_id) {
  const auto [axis, reference] = check_axis_and_reference(app, axis_id, reference_id);
  JobShape s;
  s.samples = static_cast<double>(reference.length);
  s.channels = std::max(axis.record.inputs, axis.record.outputs);
  s.states = axis.model->plant.states() + axis.model->feedback.states() + axis.model->simulator.plant.states();
  return s;
}

JobShape explicit_shape(double samples) {
  JobShape s;
  s.samples = samples;
  return s;
}

JobShape schedule_shape(App& app, std::int64_t axis_id, const Json& schedule, double& tasks) {
  JobShape shape;
  tasks = 0.0;
  for (const Json& entry : schedule) {
    const JobShape one = job_shape(app, axis_id, entry.at("reference_id").get<std::int64_t>());
    if (one.samples > shape.samples) shape = one;
    tasks += entry.at("iterations").get<double>();
  }
  return shape;
}

JobCost noilc_cost(const JobShape& shape, double iterations, const std::string& field) {
  JobCost c;
  const double N = shape.samples, n = shape.states + shape.channels;
  // The Riccati recursion keeps O(N n m) (core/ilc/noilc.h): the gains and co-states of every
  // sample, 4 n + 8 doubles a sample for one input.
  c.bytes = 8.0 * N * (4.0 * n + 8.0);
  c.seconds = iterations * N * (8.0 * n * n * n + 8.0 * n * n) / kFlopsPerSecond;
  c.field = field;
  c.basis = "norm-optimal updates over " + format_number(N) + " samples, " + format_number(n) + " states";
  return c;
}

JobCost trials_cost(const JobShape& shape, double trials, double sets, const std::string& field, double support) {
  JobCost c;
  const double N = shape.samples, C = shape.channels, n = shape.states;
  // One set: the trial's signals (r, y, e, u, u_ff, u_fb: 6 per channel, and their metrics'
  // and storage's copies) and the learner's (the learned signal and its filtered and inverted
  // intermediates), 8 per channel, and the stable inversion's state trajectories, 1 per state.
  // Calibrated on bench/job_memory.py: 1.4 … 3.5 × the measured peak (docs/reliability.md).
  const double per_set = 8.0 * N * (8.0 * C + n);
  c.bytes = sets * per_set;
  // Per trial: the closed-loop simulation (2 n (n + 2C) per sample) and the update (a stable
  // inversion of the loop, 4 n², and a zero-phase Q filter of `support` taps, 4·support per channel).
  c.seconds = trials * N * (2.0 * n * (n + 2.0 * C) + 4.0 * n * n + 4.0 * support * C) / kFlopsPerSecond;
  c.field = field;
  c.basis = format_number(trials) + " trials of " + format_number(N) + " samples × " + format_number(C) + " channels";
  return c;
}

JobCost operator+(JobCost a, const JobCost& b) {
  if (b.bytes > a.bytes) {
    a.field = b.field;
    a.basis = b.basis + "; " + a.basis;
  } else if (!b.basis.empty()) {
    a.basis += "; " + b.basis;
  }
  a.bytes += b.bytes;
  a.seconds += b.seconds;
  return a;
}

}  // namespace fftune::server
