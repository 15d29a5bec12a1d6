#pragma once
/// @file
/// What the feedforward job kinds (server/jobs/kinds/) share: their params read from JSON, the
/// schedules and targets they load, and the JSON of their results.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/ff/procedures.h"
#include "server/jobs/job_cost.h"
#include "server/jobs/job_runner.h"
#include "server/jobs/job_support.h"

namespace fftune::server::ff_jobs {

constexpr std::int64_t kMaxId = std::int64_t{1} << 62;

/// A schedule: either "schedule": [{reference_id, iterations}] or reference_id + iterations.
struct LoadedSchedule {
  std::vector<AxisAndReference> references;
  std::vector<int> iterations;
  std::vector<ScheduleEntry> entries() const {
    std::vector<ScheduleEntry> e;
    for (std::size_t i = 0; i < references.size(); ++i) e.push_back({&references[i].ref, iterations[i]});
    return e;
  }
};

/// A target signal with the axis and reference it belongs to, and where it came from.
struct Target {
  AxisAndReference ar;
  Signal signal;
  Json provenance;
};

// A submission's target, checked: the params with the session's ids filled in, and the length of
// the reference it belongs to (read without the reference's signals).
struct NormalizedTarget {
  Json params;
  std::int64_t reference_length = 0;
};

std::vector<BasisTerm> terms_from(const Json& p, const std::string& key, std::vector<BasisTerm> fallback);
std::pair<int, int> range_from(const Json& p, const std::string& key, std::pair<int, int> fallback);
/// The search of the job's params, run on the job's share of the cores.
DeltaFSearchSpec search_spec_from(const Json& p, int threads = 1, DeltaFSearchSpec start = {});
DeltaFInput input_kind_from(const Json& p);
Json normalize_schedule(const Json& p, int default_iterations);
LoadedSchedule load_schedule(App& app, std::int64_t axis_id, const Json& schedule);
std::int64_t require_axis(App& app, const Json& p);
void require_siso_parallel(const AxisView& axis, bool parallel);
Json fit_json(const BasisSpec& spec, const LeastSquaresFit& fit, const AxisModel& axis);
Json candidate_json(const DeltaFCandidate& c);
Json search_json(const DeltaFSearchResult& r);
Json ilc_history_json(const std::vector<IlcIteration>& h);
std::int64_t store_controller(App& app, JobContext& ctx, const FeedforwardController& c, const AxisView& axis, const std::string& name,
                              Json provenance, std::optional<double> fit_error);
void store_evaluation(App& app, JobContext& ctx, std::int64_t controller_id, std::int64_t reference_id, const Signal& e,
                      std::optional<std::int64_t> trial_id);
ProgressFn progress_of(JobContext& ctx);
NormalizedTarget normalize_target(App& app, const Json& p);
Target load_target(App& app, const Json& p);
/// The explicit form of deltaf_search: target and input arrays with their sample time, no axis —
/// a search result without a stored controller.
bool is_explicit_search(const Json& p);
struct ExplicitSearch {
  Signal target, input;
};
/// @throws ApiError 400 naming the field (an axis or base given, channels, lengths, all-zero data).
ExplicitSearch explicit_search(const Json& p, const InputLimits& limits);
JobCost deltaf_cost(const Json& p, double samples, int threads);
/// The shape of an ff_fit / deltaf_search target: an ILC session's reference, or the axis and
/// reference given, or (explicit form) the target array alone.
JobShape target_shape(App& app, const Json& p);
Json tuning_history_json(const std::vector<TuningIteration>& h, const LoadedSchedule& s);

}  // namespace fftune::server::ff_jobs
