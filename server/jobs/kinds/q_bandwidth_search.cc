#include "server/jobs/kinds/ilc_kinds.h"

#include <algorithm>
#include <cmath>

#include "core/ilc/procedures.h"
#include "core/stage/virtual_stage.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_job_support.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_support.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"

namespace fftune::server::ilc_jobs {

JobKind q_bandwidth_search_kind(App& app) {
  return JobKind{
      "q_bandwidth_search",
      "seed 002 Fig. 10: raise the Gaussian Q bandwidth step by step, learn at each, stop at the first divergence",
      job_schemas("q_bandwidth_search"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis, ref] = axis_reference_ids(app, p);
        const BandwidthSearchSpec spec = ilc_params::bandwidth_search().parse(p, "params");
        Json n = p;
        n["start_hz"] = spec.start_hz;
        n["step_hz"] = spec.step_hz;
        n["excitation"] = names::search_excitations().name(spec.excitation);
        return {n, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
        const BandwidthSearchSpec spec = ilc_params::bandwidth_search().parse(p, "params");
        VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id);
        const BandwidthSearchResult r = core_call([&] {
          return q_bandwidth_search(*ar.axis.model, stage, ar.ref, spec, [&ctx](double f, const std::string& m) { return ctx.progress(f, m); });
        });
        Json steps = Json::array();
        for (const auto& s : r.steps) {
          steps.push_back({{"bandwidth_hz", s.bandwidth_hz}, {"converged", s.converged}, {"status", s.status}, {"reason", s.reason},
                           {"history", history_json(s.history)}, {"eq5_max_product", number_or_null(s.eq5_max_product)}});
        }
        JobOutput out{{{"max_convergent_hz", r.max_convergent_hz}, {"eq5_first_failure_hz", number_or_null(r.eq5_first_failure_hz)},
                       {"excitation", names::search_excitations().name(spec.excitation)}, {"steps", steps}, {"plots", {"bandwidth_search"}}},
                      {}};
        if (r.best_error.length() > 0) out.signals.push_back({"best_error", r.best_error});
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        const double T = app.axes.get(app.repo, p.at("axis_id"), app.limits).record.sample_time_s;
        const BandwidthSearchSpec spec = ilc_params::bandwidth_search().parse(p, "params");
        const double max_hz = spec.max_hz > 0 ? spec.max_hz : 0.5 / T;
        const double steps = std::max(1.0, std::floor((max_hz - spec.start_hz) / spec.step_hz) + 1.0);
        return trials_cost(shape, steps * spec.learning.iterations, 3.0, "params.step_hz", spec.learning.support);
      }};
}

}  // namespace fftune::server::ilc_jobs
