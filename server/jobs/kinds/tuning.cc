#include "server/jobs/kinds/ff_kinds.h"

#include <algorithm>

#include "core/ff/procedures.h"
#include "core/lti/stability.h"
#include "core/metrics/metrics.h"
#include "server/app/tuning_service.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/ff_params.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"

namespace fftune::server::ff_jobs {

JobKind tuning_kind(App& app, TuningMethod method) {
  const bool mdi = method == TuningMethod::kMdi;
  return JobKind{
      mdi ? "mdi_ilc" : "iv_tuning",
      mdi ? "seed 003 Procedure 1: model-data integrated ILC (C_mb from the nominal model, FIR θ by instrumental variables), task by task"
          : "seed 001 Procedure 1: iterative feedforward tuning of the basis θ with bootstrapped instrumental variables, task by task",
      job_schemas(mdi ? "mdi_ilc" : "iv_tuning"),
      [&app, mdi](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t axis = require_axis(app, p);
        Json n = p;
        n["schedule"] = normalize_schedule(p, 8);
        n.erase("reference_id");
        n.erase("iterations");
        const LoadedSchedule s = load_schedule(app, axis, n["schedule"]);
        require_siso_parallel(s.references.front().axis, true);
        const TuningSpec spec = ff_params::tuning(mdi ? TuningMethod::kMdi : TuningMethod::kIvBasis).parse(p, "params");
        if (mdi) core_call([&] { validate(spec.mdi); });
        else terms_from(p, "terms", {});
        return {n, axis};
      },
      [&app, method, mdi](JobContext& ctx) {
        const Json& p = ctx.params();
        const LoadedSchedule s = load_schedule(app, p.at("axis_id"), p.at("schedule"));
        const AxisView& axis = s.references.front().axis;
        TuningSpec spec = ff_params::tuning(method).parse(p, "params");
        // One estimator for the run, whichever settings the method's table filled.
        if (mdi) spec.iv.estimator = spec.mdi.estimator;
        else spec.mdi.estimator = spec.iv.estimator;
        spec.iv.terms = terms_from(p, "terms", spec.iv.terms);
        VirtualStage stage = job_stage(*axis.model, ctx.job().id);
        IterativeTuner tuner = core_call([&] { return IterativeTuner(*axis.model, spec); });
        const TuningOutcome outcome = core_call([&] { return run_tuning(tuner, stage, s.entries(), progress_of(ctx)); });
        std::string reason = outcome.reason;
        const auto& terms = spec.iv.terms;
        if (!mdi && outcome.diverged && std::find(terms.begin(), terms.end(), BasisTerm::kPosition) == terms.end()) {
          if (roots_at_z_one(axis.model->plant.poles()) == 0)
            reason += "; the basis has no position term but this plant has a static gain (no pole at z = 1): add \"position\" to terms";
        }
        // A diverged tuning is a failure, not a result: no candidate controller comes of it.
        if (outcome.diverged) throw ApiError::unprocessable("the tuning diverged: " + reason + "; no controller was stored", "params.schedule");
        const FeedforwardController c = tuner.controller();
        const AxisAndReference& last = s.references.back();
        const TrialSignals t = run_controller(c, stage, last.ref);
        const ErrorMetrics m = error_metrics(t.e);
        Json prov = {{"schedule", p.at("schedule")}, {"estimator", names::estimators().name(spec.iv.estimator)}};
        const std::int64_t id = store_controller(app, ctx, c, axis, std::string(mdi ? "MDI-ILC" : "IV basis") + " (job " + std::to_string(ctx.job().id) + ")",
                                                 prov, std::nullopt);
        store_evaluation(app, ctx, id, last.reference.id, t.e, std::nullopt);
        Json result = {{"history", tuning_history_json(tuner.history(), s)}, {"theta", vector_to_json(tuner.theta())}, {"controller_id", id},
                       {"final", {{"reference_id", last.reference.id}, {"rms", m.rms(0)}, {"max", m.max_abs(0)}}},
                       {"status", outcome.completed ? std::string("completed") : "stopped"},
                       {"reason", reason},
                       {"plots", {"iterations", "errors", "bode"}}};
        if (!mdi) {
          result["terms"] = Json::array();
          for (BasisTerm b : terms) result["terms"].push_back(to_string(b));
          // Each task's update: its uncertainty (right under IV, core/ff/iv_tuning.h) and whether
          // the instrument bootstrap converged within M.
          Json updates = Json::array(), warnings = Json::array();
          for (const TuningIteration& it : tuner.history()) {
            updates.push_back({{"iteration", it.iteration}, {"standard_errors", vector_to_json(it.standard_errors)},
                               {"noise_std", it.noise_std},
                               {"bootstrap_iterations", it.bootstrap_iterations}, {"bootstrap_converged", it.bootstrap_converged},
                               {"bootstrap_change_se", it.bootstrap_change_se}});
            if (!it.warning.empty()) warnings.push_back("task " + std::to_string(it.iteration) + ": " + it.warning);
          }
          result["updates"] = updates;
          result["warnings"] = warnings;
        }
        return JobOutput{result, {{"final_error", t.e}}};
      },
      [&app, mdi](const Json& p) {
        double tasks = 0.0;
        const JobShape shape = schedule_shape(app, p.at("axis_id"), p.at("schedule"), tasks);
        // The instruments, regressors and their bootstrap copies: 4 columns per parameter of θ.
        const double theta = mdi ? static_cast<double>(ff_params::tuning(TuningMethod::kMdi).parse(p, "params").mdi.taps)
                                 : static_cast<double>(p.contains("terms") ? p["terms"].size() : 4);
        JobCost estimator;
        estimator.bytes = 8.0 * shape.samples * 4.0 * theta;
        estimator.seconds = tasks * shape.samples * 8.0 * theta * theta / kFlopsPerSecond;
        return trials_cost(shape, 2.0 * tasks, 3.0, "params.schedule") + estimator;
      }};
}

}  // namespace fftune::server::ff_jobs
