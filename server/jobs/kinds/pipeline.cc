#include "server/jobs/kinds/ff_kinds.h"

#include <algorithm>

#include "core/ff/procedures.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/ff_params.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"

namespace fftune::server::ff_jobs {

JobKind pipeline_kind(App& app) {
  return JobKind{
      "pipeline",
      "seed 000's whole procedure: learn ILC, fit acc/jerk/snap, learn the residual with it applied, search ΔF, evaluate",
      job_schemas("pipeline"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis_view, reference] = checked_axis_and_reference(app, p);
        const std::int64_t axis = axis_view.record.id;
        require_siso_parallel(axis_view, false);
        const PipelineSpec spec = ff_params::pipeline().parse(p, "params");
        Json n = p;
        n["ilc_iterations"] = spec.ilc.max_iterations;
        Json others = Json::array();
        if (p.contains("evaluate_reference_ids")) {
          if (!p["evaluate_reference_ids"].is_array() || p["evaluate_reference_ids"].size() > 20)
            throw ApiError::bad_request("must be an array of at most 20 reference ids", "params.evaluate_reference_ids");
          for (std::size_t i = 0; i < p["evaluate_reference_ids"].size(); ++i) {
            const std::string path = "params.evaluate_reference_ids[" + std::to_string(i) + "]";
            if (!p["evaluate_reference_ids"][i].is_number_integer()) throw ApiError::bad_request("must be an id", path);
            check_axis_and_reference(app, axis, p["evaluate_reference_ids"][i].get<std::int64_t>(), path);
            others.push_back(p["evaluate_reference_ids"][i]);
          }
        }
        n["evaluate_reference_ids"] = others;
        n["pole_margin"] = spec.search.pole_margin;
        n["pad_references"] = spec.pad_references;
        terms_from(p, "terms", {});
        input_kind_from(p);
        core_call([&] { validate(search_spec_from(p, 1, spec.search), reference.length); });
        return {n, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
        std::vector<AxisAndReference> other_ar;
        std::vector<Reference> others;
        std::vector<std::int64_t> ref_ids{ar.reference.id};
        for (const auto& id : p.at("evaluate_reference_ids")) {
          other_ar.push_back(load_axis_and_reference(app, ar.axis.record.id, id.get<std::int64_t>()));
          others.push_back(other_ar.back().ref);
          ref_ids.push_back(id.get<std::int64_t>());
        }
        PipelineSpec spec = ff_params::pipeline().parse(p, "params");
        spec.basis.terms = terms_from(p, "terms", spec.basis.terms);
        spec.deltaf_input = input_kind_from(p);
        spec.search = search_spec_from(p, app.compute_threads, spec.search);
        spec.search.keep_going = [&ctx] { return ctx.keep_going(); };
        VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id);
        const PipelineResult r = core_call([&] { return run_pipeline(*ar.axis.model, stage, ar.ref, others, spec, progress_of(ctx)); });

        const Json provenance = {{"reference_id", ar.reference.id}, {"ilc", "learned in this job (tc_inversion)"}};
        Json ids = Json::object();
        ids["basis"] = store_controller(app, ctx, *r.basis, ar.axis, "acc/jerk/snap fit (pipeline job " + std::to_string(ctx.job().id) + ")",
                                        provenance, r.basis_fit.residual_rms);
        if (r.basis_deltaf && r.deltaf_decision.accepted) {  // a rejected ΔF is evaluated, not stored
          ids["basis+deltaf"] = store_controller(app, ctx, *r.basis_deltaf, ar.axis,
                                                 "acc/jerk/snap + ΔF (pipeline job " + std::to_string(ctx.job().id) + ")", provenance,
                                                 r.selected ? r.selected->output_error_rms : r.search.best.output_error_rms);
        }
        JobOutput out;
        Json stages = Json::array();
        for (const PipelineStage& s : r.stages) {
          const std::int64_t ref_id = ref_ids[static_cast<std::size_t>(s.reference_index)];
          stages.push_back({{"name", s.name}, {"reference_id", ref_id}, {"rms", s.rms}, {"max", s.max_abs}});
          out.signals.push_back({"error_" + s.name + "_" + std::to_string(s.reference_index), s.error});
          if (ids.contains(s.name)) store_evaluation(app, ctx, ids[s.name].get<std::int64_t>(), ref_id, s.error, std::nullopt);
        }
        const double T = ar.axis.record.sample_time_s;
        out.signals.push_back({"ilc_signal", r.ilc_signal});
        out.signals.push_back({"basis_fit", Signal(r.ilc_signal.samples() - Eigen::MatrixXd(r.basis_fit.residual), T)});
        out.signals.push_back({"residual_signal", r.residual_signal});
        if (r.search.found) {
          // The selected candidate on the reference as the stages ran on it (padded), as long as the
          // residual it was fitted to.
          const Signal& input = r.training->derivative(spec.deltaf_input == DeltaFInput::kSnap ? 4 : 2);
          const DeltaFModel& selected = r.basis_deltaf && r.basis_deltaf->deltaf() ? *r.basis_deltaf->deltaf() : r.search.best_model;
          out.signals.push_back({"deltaf_output", selected.apply(input)});
        }
        out.signals.push_back({"reference", r.training->position});
        const Json basis = fit_json(spec.basis, r.basis_fit, *ar.axis.model);
        out.result = {{"stages", stages},
                      {"reference_ids", ref_ids},
                      {"basis", basis},
                      {"coefficients", basis.at("coefficients")},
                      {"deltaf", search_json(r.search)},
                      {"deltaf_decision",
                       {{"accepted", r.deltaf_decision.accepted},
                        {"reason", r.deltaf_decision.reason},
                        {"pole_margin", r.deltaf_decision.pole_margin},
                        {"pole_radius", r.deltaf_decision.pole_radius},
                        {"dc_gain_relative_to_basis", r.deltaf_decision.dc_gain_relative_to_basis}}},
                      {"recommended", r.recommended},
                      {"recommendation_reason", r.recommendation_reason},
                      {"padding",
                       {{"lead_in_samples", r.padding.lead_in},
                        {"dwell_samples", r.padding.dwell},
                        {"lead_in_needed", r.padding.lead_in_needed},
                        {"dwell_needed", r.padding.dwell_needed},
                        {"reason", r.padding.reason}}},
                      {"deltaf_selection", names::deltaf_selections().name(spec.deltaf_selection)},
                      {"deltaf_first_flat", r.first_flat ? candidate_json(*r.first_flat) : Json(nullptr)},
                      {"deltaf_selected", r.selected ? candidate_json(*r.selected) : Json(nullptr)},
                      {"ilc_history", ilc_history_json(r.ilc_history)},
                      {"residual_history", ilc_history_json(r.residual_history)},
                      {"controller_ids", ids},
                      {"plots", {"basis_fit", "deltaf_per_d", "deltaf_fit", "errors", "bode"}}};
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        JobShape longest = shape;
        for (const auto& id : p.at("evaluate_reference_ids")) {
          const JobShape other = job_shape(app, p.at("axis_id"), id.get<std::int64_t>());
          longest.samples = std::max(longest.samples, other.samples);
        }
        const double iterations = p.at("ilc_iterations").get<double>();
        const double evaluations = 4.0 * static_cast<double>(1 + p.at("evaluate_reference_ids").size());
        return trials_cost(shape, 2.0 * iterations, 3.0, "params.ilc_iterations") + trials_cost(longest, evaluations, 1.0, "params.evaluate_reference_ids") +
               deltaf_cost(p, shape.samples, app.compute_threads);
      }};
}

}  // namespace fftune::server::ff_jobs
