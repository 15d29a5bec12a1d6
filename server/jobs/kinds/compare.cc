#include "server/jobs/kinds/ff_kinds.h"

#include <algorithm>

#include "core/ff/procedures.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/ff_params.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"

namespace fftune::server::ff_jobs {

JobKind compare_kind(App& app) {
  return JobKind{
      "compare",
      "seed 003 Tables 1–2: several feedforward methods on one schedule of references, RMS and max error per iteration",
      job_schemas("compare"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t axis = require_axis(app, p);
        Json n = p;
        n["schedule"] = normalize_schedule(p, 5);
        const LoadedSchedule s = load_schedule(app, axis, n["schedule"]);
        require_siso_parallel(s.references.front().axis, true);
        if (!p.contains("methods") || !p["methods"].is_array() || p["methods"].empty())
          throw ApiError::bad_request("must be a non-empty array of method names", "params.methods");
        for (std::size_t i = 0; i < p["methods"].size(); ++i)
          if (!p["methods"][i].is_string()) throw ApiError::bad_request("must be a method name", "params.methods[" + std::to_string(i) + "]");
        const auto methods = p["methods"].get<std::vector<std::string>>();
        core_call([&] { validate_methods(methods); });
        ff_params::compare().parse(p, "params");
        const bool carries = std::find(methods.begin(), methods.end(), "noilc") != methods.end() ||
                             std::find(methods.begin(), methods.end(), "ilc") != methods.end();
        if (carries)
          for (const auto& r : s.references)
            if (r.ref.length() != s.references.front().ref.length())
              throw ApiError::bad_request("noilc and ilc carry their learned signal from one reference to the next: every reference of the schedule "
                                          "needs the same length (" + std::to_string(s.references.front().ref.length()) + " samples; reference " +
                                              std::to_string(r.reference.id) + " has " + std::to_string(r.ref.length()) + ")",
                                          "params.schedule");
        return {n, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const LoadedSchedule s = load_schedule(app, p.at("axis_id"), p.at("schedule"));
        const AxisView& axis = s.references.front().axis;
        CompareSpec spec = ff_params::compare().parse(p, "params");
        spec.methods = p.at("methods").get<std::vector<std::string>>();
        VirtualStage stage = job_stage(*axis.model, ctx.job().id);
        const CompareResult r = core_call([&] { return compare_methods(*axis.model, stage, s.entries(), spec, progress_of(ctx)); });
        Json iterations = Json::array();
        for (const auto& it : r.iterations) {
          iterations.push_back({{"iteration", it.iteration}, {"reference_id", s.references[static_cast<std::size_t>(it.reference_index)].reference.id},
                                {"rms", it.rms}, {"max", it.max_abs}, {"max_u", it.max_u}, {"saturated_samples", it.saturated_samples}});
        }
        Json ids = Json::object();
        for (const auto& [m, c] : r.controllers) {
          if (c.kind() == "zpetc" || c.kind() == "zmetc" || c.kind() == "nmpzitc" || m == "basis" || m == "iv" || m == "mdi" || m == "basis_ls" || m == "mdi_ls")
            ids[m] = store_controller(app, ctx, c, axis, m + " (compare job " + std::to_string(ctx.job().id) + ")", {{"schedule", p.at("schedule")}, {"method", m}},
                                      std::nullopt);
        }
        JobOutput out;
        for (const auto& [m, e] : r.last_errors) out.signals.push_back({"error_" + m, e});
        out.result = {{"methods", spec.methods}, {"iterations", iterations}, {"controller_ids", ids}, {"plots", {"iterations", "errors", "bode"}}};
        if (std::find(spec.methods.begin(), spec.methods.end(), "noilc") != spec.methods.end()) {
          Json w = {{"we", r.noilc_weights.we}, {"wu", r.noilc_weights.wu}, {"wdu", r.noilc_weights.wdu}, {"chosen_within_range", r.noilc_choice.has_value()}};
          if (r.noilc_choice) {
            w["relative_wu"] = r.noilc_choice->relative_wu;
            w["predicted_peak_fraction"] = r.noilc_choice->predicted_peak_fraction;
            w["within"] = r.noilc_choice->within;
          }
          out.result["noilc_weights"] = w;
        }
        return out;
      },
      [&app](const Json& p) {
        double tasks = 0.0;
        const JobShape shape = schedule_shape(app, p.at("axis_id"), p.at("schedule"), tasks);
        const double methods = static_cast<double>(p.at("methods").size());
        return trials_cost(shape, methods * tasks, 3.0, "params.schedule") + noilc_cost(shape, tasks, "params.schedule");
      }};
}

}  // namespace fftune::server::ff_jobs
