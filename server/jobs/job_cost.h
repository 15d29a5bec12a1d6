#pragma once
/// @file
/// What a job will take, estimated from its params when it is submitted — before it is queued —
/// so that one request cannot take the daemon down (issue 19: a deltaf_search of d = [0, 24999]
/// at N = 10⁵ allocated a 20 GB matrix and the kernel killed the daemon; a Wigner–Ville map of a
/// long trial is N × M doubles). Every kind has a cost model (JobKind::cost); JobRunner::submit
/// refuses a job whose estimate exceeds the daemon's budget (--job-memory-mb, --job-time-limit-s)
/// with a 422 naming the parameter the cost grows with, and POST /api/v1/jobs answers the
/// estimate with the job.
///
/// The models are upper bounds, checked against the kernel's peak-RSS count of real runs by
/// bench/job_memory.py (docs/reliability.md "Job budgets" has its table): memory is the signals
/// a run holds at once (8 bytes a sample, per channel and per state of the closed loop, times the
/// number of signal sets each kind keeps) plus the kind's large structures, stated where they are
/// computed (deltaf_search_cost beside the ΔF search, the Wigner–Ville map's M × N); time counts
/// the arithmetic at kFlopsPerSecond, a rate this class of machine beats by several times, so
/// that only jobs that would run for hours are refused.

#include <cstddef>
#include <string>

#include "server/app/app.h"
#include "server/json/json_util.h"

namespace fftune::server {

/// The arithmetic rate time estimates assume (one core, conservative).
inline constexpr double kFlopsPerSecond = 1e9;

/// A job's estimated cost.
struct JobCost {
  double bytes = 0.0;    ///< peak heap of the run beyond the daemon's own
  double seconds = 0.0;  ///< run time at kFlopsPerSecond
  std::string field;     ///< the params field the cost grows with most, e.g. "params.d" (named in a refusal)
  std::string basis;     ///< what the estimate counts, in words
  /// {"bytes", "seconds", "basis"}.
  Json to_json() const;
};

/// The daemon's budget for one job.
struct JobBudget {
  std::size_t max_bytes = std::size_t{768} << 20;  ///< --job-memory-mb (768)
  double max_seconds = 3600.0;                     ///< --job-time-limit-s (3600)
};

/// @throws ApiError 422 naming cost.field, the estimate and the limit, if the job exceeds the budget.
void require_within_budget(const JobCost& cost, const JobBudget& budget, const std::string& kind);

/// What the cost models read of a job: the size of the signals it runs on and of the loop.
struct JobShape {
  double samples = 0.0;   ///< N of the (longest) reference or trial
  double channels = 1.0;  ///< the axis's outputs (= inputs)
  double states = 0.0;    ///< states of plant + feedback controller (and the simulator's plant)
};

/// The shape of a job on an axis and a reference (records only, no signals read).
/// @throws ApiError as check_axis_and_reference.
JobShape job_shape(App& app, std::int64_t axis_id, std::int64_t reference_id);
/// The shape of `samples` samples on one channel without an axis (explicit arrays).
JobShape explicit_shape(double samples);
/// The shape of a normalized schedule [{reference_id, iterations}] on an axis (the longest
/// reference), and in `tasks` the sum of its iterations.
JobShape schedule_shape(App& app, std::int64_t axis_id, const Json& schedule, double& tasks);

/// Norm-optimal ILC updates (seed 003 Theorem 1 by the Riccati recursion): the gains and
/// co-states of every sample, `iterations` times.
JobCost noilc_cost(const JobShape& shape, double iterations, const std::string& field);

/// `trials` runs of the virtual stage with a learning update after each (an ILC iteration, an
/// IV task, an evaluation): memory of `sets` sets of trial signals and learner state alive at
/// once, time of the simulation and the update (closed loop of `states`, a Q filter of
/// `support` taps).
JobCost trials_cost(const JobShape& shape, double trials, double sets, const std::string& field, double support = 50.0);

/// Adds b to a (bytes and seconds add; the field and basis of the larger memory term stay).
JobCost operator+(JobCost a, const JobCost& b);

}  // namespace fftune::server
