#include "server/jobs/kinds/ilc_kinds.h"

#include "core/common/error.h"
#include "core/ilc/noilc.h"
#include "core/lti/interconnect.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"
#include "server/app/ilc_service.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_job_support.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_support.h"
#include "server/json/enum_names.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ilc_jobs {

JobKind noilc_kind(App& app) {
  return JobKind{
      "noilc",
      "seed 003 Theorem 1: norm-optimal ILC on the virtual stage (creates and runs a session)",
      job_schemas("noilc"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis, ref] = axis_reference_ids(app, p);
        const ilc_params::NoilcParams q = ilc_params::noilc().parse(p, "params");
        Json n = p;
        n["iterations"] = q.iterations;
        n["we"] = q.we;
        // wu absent: chosen when the job runs, within the axis's input range.
        if (q.wu) n["wu"] = *q.wu;
        n["wdu"] = q.wdu;
        return {n, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
        // W_u: as given, or the smallest that keeps the feedforward within 80 % of the axis's
        // input range on the nominal model (core/ilc/noilc.h noilc_weights_within).
        const AxisModel& model = *ar.axis.model;
        const ilc_params::NoilcParams q = ilc_params::noilc().parse(p, "params");
        NoilcWeights weights{q.we, q.wu.value_or(0.0), q.wdu};
        Json weights_json = {{"chosen_within_range", false}};
        if (!q.wu && model.simulator.input_range && model.structure == FeedforwardStructure::kParallel) {
          const LoopSystems loops = core_call([&] { return loop_systems(model.plant, model.feedback); });
          Eigen::MatrixXd r = Eigen::MatrixXd::Zero(ar.ref.length(), model.plant.outputs());
          r.leftCols(ar.ref.position.channels()) = ar.ref.position.samples();
          const Signal e0 = filter_causal(loops.sensitivity, Signal(r, model.sample_time_s));
          const InputRange& range = *model.simulator.input_range;
          const NoilcWeightChoice c = core_call([&] {
            std::optional<NoilcNoise> noise;
            if (model.simulator.noise_std.size() == model.plant.outputs()) noise = NoilcNoise{loops.sensitivity, model.simulator.noise_std, 1};
            return noilc_weights_within(loops.process_sensitivity, {e0}, range.max.cwiseMin(-range.min), weights, 5, 0.8, noise);
          });
          weights = c.weights;
          weights_json = {{"chosen_within_range", true}, {"relative_wu", c.relative_wu},
                          {"predicted_peak_fraction", c.predicted_peak_fraction}, {"within", c.within}};
        }
        weights_json["we"] = weights.we;
        weights_json["wu"] = weights.wu;
        weights_json["wdu"] = weights.wdu;
        const Json body = {{"stage", "sim"}, {"algorithm", "noilc"}, {"we", weights.we}, {"wu", weights.wu}, {"wdu", weights.wdu},
                           {"gamma", q.gamma}, {"max_iterations", q.iterations}, {"convergence_tolerance", 0.0}};
        const Json parameters = normalize_ilc_parameters(body, *ar.axis.model, ar.ref.length());
        const int channels = ar.axis.model->structure == FeedforwardStructure::kParallel ? ar.axis.record.inputs : ar.axis.record.outputs;
        storage::NewIlcSession ns{ar.axis.record.id, ar.reference.id, "sim", "noilc", dump(parameters), "waiting_for_trial",
                                  Signal::zeros(ar.ref.length(), channels, ar.axis.record.sample_time_s), ctx.job().stamp.created_by};
        const storage::IlcSessionRecord rec = app.repo.create_ilc_session(ns);
        LoadedSession s = load_session(app, rec.id);
        VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id);
        const int n = q.iterations;
        Json max_u = Json::array(), saturated = Json::array();
        for (int i = 0; i < n && s.learner->status() == IlcStatus::kWaitingForTrial; ++i) {
          const TrialSignals t = stage.run({ar.ref.position, s.learner->feedforward(), std::nullopt});
          max_u.push_back(t.command_peak.size() > 0 ? t.command_peak.maxCoeff() : (t.u_fb.samples() + t.u_ff.samples()).cwiseAbs().maxCoeff());
          saturated.push_back(t.saturated_samples.size() > 0 ? t.saturated_samples.sum() : 0);
          const TrialContext tc{s.axis.record, *s.axis.model, &s.reference, app.limits};
          storage::NewTrial trial = trial_from_simulation(t, tc, {{"stage", "sim"}, {"job_id", ctx.job().id}});
          trial.created_by = ctx.job().stamp.created_by;
          learn_from_trial(app, s, t, std::move(trial));
          if (!ctx.progress(static_cast<double>(i + 1) / n, "iteration " + std::to_string(i + 1))) throw Cancelled();
        }
        const Json history = run_history_json(s.learner->history());
        return JobOutput{{{"session_id", rec.id}, {"history", history}, {"status", std::string(names::ilc_statuses().name(s.learner->status()))}, {"weights", weights_json},
                          {"max_u", max_u}, {"saturated_samples", saturated}},
                         {}};
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        const double iterations = ilc_params::noilc().parse(p, "params").iterations;
        return trials_cost(shape, iterations, 3.0, "params.iterations") + noilc_cost(shape, iterations, "params.iterations");
      }};
}

}  // namespace fftune::server::ilc_jobs
