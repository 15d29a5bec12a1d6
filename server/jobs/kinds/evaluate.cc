#include "server/jobs/kinds/ff_kinds.h"

#include "core/ff/procedures.h"
#include "core/metrics/metrics.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ff_jobs {

JobKind evaluate_kind(App& app) {
  return JobKind{
      "evaluate",
      "run a controller's feedforward on one or more references on the virtual stage; stores the trials and the evaluations",
      job_schemas("evaluate"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "controller_id", "params", 1, kMaxId);
        const auto c = app.repo.get_controller(id);
        if (!c) throw ApiError::unprocessable("controller " + std::to_string(id) + " does not exist", "params.controller_id");
        if (!p.contains("reference_ids") || !p["reference_ids"].is_array() || p["reference_ids"].empty() || p["reference_ids"].size() > 50)
          throw ApiError::bad_request("must be an array of 1 … 50 reference ids", "params.reference_ids");
        const auto u = c->kind == "ilc_signal" ? app.repo.get_controller_signal(id, "u_ff") : std::nullopt;
        const FeedforwardController controller = controller_from_record(*c, u);
        for (std::size_t i = 0; i < p["reference_ids"].size(); ++i) {
          const std::string path = "params.reference_ids[" + std::to_string(i) + "]";
          if (!p["reference_ids"][i].is_number_integer()) throw ApiError::bad_request("must be an id", path);
          const AxisAndReference ar = load_axis_and_reference(app, c->axis_id, p["reference_ids"][i].get<std::int64_t>(), path);
          try {
            controller.feedforward(ar.ref);
          } catch (const InvalidArgument& e) {
            throw ApiError::bad_request(e.reason(), path);
          }
        }
        return {p, c->axis_id};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const auto c = app.repo.get_controller(p.at("controller_id"));
        if (!c) throw ApiError::not_found("controller " + std::to_string(p.at("controller_id").get<std::int64_t>()) + " was deleted");
        const auto u = c->kind == "ilc_signal" ? app.repo.get_controller_signal(c->id, "u_ff") : std::nullopt;
        const FeedforwardController controller = controller_from_record(*c, u);
        Json evaluations = Json::array();
        JobOutput out;
        const std::size_t n = p.at("reference_ids").size();
        for (std::size_t i = 0; i < n; ++i) {
          const std::int64_t ref_id = p["reference_ids"][i];
          const AxisAndReference ar = load_axis_and_reference(app, c->axis_id, ref_id);
          VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id * 31 + static_cast<std::int64_t>(i));
          const TrialSignals t = core_call([&] { return run_controller(controller, stage, ar.ref); });
          const TrialContext tc{ar.axis.record, *ar.axis.model, &ar.reference, app.limits};
          const std::int64_t trial_id =
              app.repo.create_trial(trial_from_simulation(t, tc, {{"stage", "sim"}, {"controller_id", c->id}, {"job_id", ctx.job().id}})).id;
          store_evaluation(app, ctx, c->id, ref_id, t.e, trial_id);
          const ErrorMetrics m = error_metrics(t.e);
          evaluations.push_back({{"reference_id", ref_id}, {"trial_id", trial_id}, {"rms", m.rms(0)}, {"max", m.max_abs(0)}});
          out.signals.push_back({"error_" + std::to_string(i), t.e});
          if (!ctx.progress(static_cast<double>(i + 1) / static_cast<double>(n), "reference " + std::to_string(ref_id))) throw Cancelled();
        }
        out.result = {{"controller_id", c->id}, {"evaluations", evaluations}, {"plots", {"errors", "bode"}}};
        return out;
      },
      [&app](const Json& p) {
        const auto c = app.repo.get_controller(p.at("controller_id"));
        if (!c) throw ApiError::unprocessable("controller does not exist", "params.controller_id");
        double trials = 0.0;
        JobShape longest;
        for (const auto& id : p.at("reference_ids")) {
          const JobShape one = job_shape(app, c->axis_id, id.get<std::int64_t>());
          if (one.samples > longest.samples) longest = one;
          trials += 1.0;
        }
        return trials_cost(longest, trials, 2.0, "params.reference_ids");
      }};
}

}  // namespace fftune::server::ff_jobs
