#include "server/jobs/ilc_jobs.h"

#include "server/jobs/job_support.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/ilc/noilc.h"
#include "core/ilc/procedures.h"
#include "core/lti/interconnect.h"
#include "core/signal/filter.h"
#include "core/ilc/wigner_ville.h"
#include "core/stage/virtual_stage.h"
#include "server/app/ilc_service.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_params.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {

namespace {

Json history_json(const std::vector<IlcIteration>& history) {
  Json h = Json::array();
  for (const auto& it : history) {
    Json j = ilc_iteration_metrics(it);
    j["iteration"] = it.iteration;
    h.push_back(j);
  }
  return h;
}

Json segments_json(const std::vector<DetectedSegment>& segments) {
  Json a = Json::array();
  for (const auto& s : segments) {
    a.push_back({{"time_s", s.time_s}, {"start_s", s.start_s}, {"end_s", s.end_s}, {"frequency_hz", s.frequency_hz}, {"axis", s.channels}});
  }
  return a;
}

/// Decimates a WVTF map to at most `max_columns` time columns (max |value| per block, sign kept).
Signal wvtf_signal(const WignerVille& w, double T, Eigen::Index max_columns) {
  const Eigen::Index N = w.values.cols(), M = w.values.rows();
  const Eigen::Index block = std::max<Eigen::Index>(1, (N + max_columns - 1) / max_columns);
  const Eigen::Index cols = (N + block - 1) / block;
  Eigen::MatrixXd out(cols, M);  // rows: time, cols: frequency
  for (Eigen::Index c = 0; c < cols; ++c) {
    for (Eigen::Index m = 0; m < M; ++m) {
      double best = 0.0;
      for (Eigen::Index k = c * block; k < std::min(N, (c + 1) * block); ++k) {
        if (std::abs(w.values(m, k)) > std::abs(best)) best = w.values(m, k);
      }
      out(c, m) = best;
    }
  }
  return Signal(std::move(out), T * static_cast<double>(block));
}

}  // namespace

void register_ilc_jobs(JobRunner& runner, App& app) {
  runner.add_kind(JobKind{
      "ilc_run",
      "run an ILC session on the virtual stage for a number of iterations (POST /ilc-sessions/{id}/run)",
      ilc_job_schemas("ilc_run"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "session_id", "params", 1, std::int64_t{1} << 62);
        const int n = static_cast<int>(require_integer(p, "iterations", "params", 1, 1000));
        const auto s = app.repo.get_ilc_session(id);
        if (!s) throw ApiError::unprocessable("ILC session " + std::to_string(id) + " does not exist", "params.session_id");
        if (s->stage != "sim") throw ApiError::bad_request("only sessions on the virtual stage (stage sim) can be run", "params.session_id");
        if (s->status != "waiting_for_trial") throw ApiError::conflict("ILC session " + std::to_string(id) + " is " + s->status);
        // The target iteration makes a re-queued run (after a restart) resume, not start over.
        return {{{"session_id", id}, {"iterations", n}, {"until_iteration", s->iteration + n}}, s->axis_id};
      },
      [&app](JobContext& ctx) {
        const std::int64_t id = ctx.params().at("session_id");
        const int until = ctx.params().at("until_iteration");
        LoadedSession s = load_session(app, id);
        app.repo.set_ilc_session_status(id, "running", "learning on the virtual stage (job " + std::to_string(ctx.job().id) + ")");
        VirtualStage stage(s.axis.model->simulator);
        const int start = s.learner->iteration();
        try {
          while (s.learner->status() == IlcStatus::kWaitingForTrial && s.learner->iteration() < until) {
            const int it = s.learner->iteration();
            const std::uint64_t seed = s.axis.model->simulator.seed * 1000003ull + static_cast<std::uint64_t>(id) * 10007ull + static_cast<std::uint64_t>(it);
            const Reference ref = reference_from_record(s.reference);
            const TrialSignals t = stage.run({ref.position, s.learner->feedforward(), seed});
            const TrialContext tc{s.axis.record, *s.axis.model, &s.reference, app.limits};
            storage::NewTrial trial = trial_from_simulation(t, tc, {{"stage", "sim"}, {"seed", seed}, {"job_id", ctx.job().id}});
            trial.created_by = ctx.job().stamp.created_by;
            learn_from_trial(app, s, t, std::move(trial));
            const double done = static_cast<double>(s.learner->iteration() - start) / std::max(1, until - start);
            if (!ctx.progress(done, "iteration " + std::to_string(s.learner->iteration()))) throw Cancelled();
          }
        } catch (const Cancelled&) {
          if (!ctx.stopping()) {
            app.repo.set_ilc_session_status(id, to_string(s.learner->status()), s.learner->status_reason());
          }
          throw;
        }
        // A session that is still waiting stays waiting (more runs or uploads may follow).
        app.repo.set_ilc_session_status(id, to_string(s.learner->status()), s.learner->status_reason());
        Json history = Json::array();
        for (const auto& h : s.learner->history()) history.push_back({{"iteration", h.iteration}, {"rms", per_axis(h.rms)}, {"max", per_axis(h.max_abs)}});
        return JobOutput{{{"session_id", id}, {"status", to_string(s.learner->status())}, {"iteration", s.learner->iteration()}, {"history", history}}, {}};
      },
      [&app](const Json& p) {
        const auto session = app.repo.get_ilc_session(p.at("session_id"));
        if (!session) throw ApiError::unprocessable("ILC session does not exist", "params.session_id");
        const JobShape shape = job_shape(app, session->axis_id, session->reference_id);
        const double iterations = p.at("iterations").get<double>();
        const JobCost c = trials_cost(shape, iterations, 3.0, "params.iterations");
        return session->algorithm == "noilc" ? c + noilc_cost(shape, iterations, "params.iterations") : c;
      }});

  runner.add_kind(JobKind{
      "q_bandwidth_search",
      "seed 002 Fig. 10: raise the Gaussian Q bandwidth step by step, learn at each, stop at the first divergence",
      ilc_job_schemas("q_bandwidth_search"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis, ref] = axis_reference_ids(app, p);
        const BandwidthSearchSpec spec = ilc_params::bandwidth_search().parse(p, "params");
        Json n = p;
        n["start_hz"] = spec.start_hz;
        n["step_hz"] = spec.step_hz;
        n["excitation"] = ilc_params::excitations().name(spec.excitation);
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
                       {"excitation", ilc_params::excitations().name(spec.excitation)}, {"steps", steps}, {"plots", {"bandwidth_search"}}},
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
      }});

  runner.add_kind(JobKind{
      "wvtf",
      "seed 002 sec. V-B: Wigner–Ville distribution of a trial's error and its α-segments above the LTI bandwidth",
      ilc_job_schemas("wvtf"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "trial_id", "params", 1, std::int64_t{1} << 62);
        const auto t = app.repo.get_trial(id, false);
        if (!t) throw ApiError::unprocessable("trial " + std::to_string(id) + " does not exist", "params.trial_id");
        const ilc_params::WvtfParams w = ilc_params::wvtf().parse(p, "params");
        Json n = p;
        n["window"] = w.window;
        n["lti_bandwidth_hz"] = require_positive_number(p, "lti_bandwidth_hz", "params");
        if (2 * n["window"].get<std::int64_t>() + 1 > t->length) throw ApiError::bad_request("2 N_W + 1 exceeds the trial length", "params.window");
        if (n["lti_bandwidth_hz"].get<double>() >= 0.5 / t->sample_time_s) throw ApiError::bad_request("must be below the Nyquist frequency", "params.lti_bandwidth_hz");
        return {n, t->axis_id};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const auto t = app.repo.get_trial(p.at("trial_id"), true);
        if (!t) throw ApiError::not_found("trial " + std::to_string(p.at("trial_id").get<std::int64_t>()) + " was deleted");
        const Signal* e = find_signal(*t, "e");
        if (!e) throw ApiError::bad_request("the trial has no error signal", "params.trial_id");
        ilc_params::WvtfParams w = ilc_params::wvtf().parse(p, "params");
        w.detection.lti_bandwidth_hz = p.at("lti_bandwidth_hz");
        const int window = w.window;
        const auto segments = core_call([&] { return detect_alpha_segments(*e, window, w.detection); });
        JobOutput out{{{"alpha_segments", segments_json(segments)}, {"window", window}, {"rule", "see docs/algorithms.md (α-segment detection)"},
                       {"plots", {"wvtf"}}},
                      {{"error", *e}}};
        for (Eigen::Index c = 0; c < e->channels(); ++c) {
          if (!ctx.progress(static_cast<double>(c) / static_cast<double>(e->channels()), "channel " + std::to_string(c))) throw Cancelled();
          out.signals.push_back({"wvtf_" + std::to_string(c), wvtf_signal(wigner_ville(*e, window, c), e->sample_time_s(), 1500)});
        }
        out.result["frequency_bins"] = out.signals.back().signal.channels();
        return out;
      },
      [&app](const Json& p) {
        const auto t = app.repo.get_trial(p.at("trial_id"), false);
        if (!t) throw ApiError::unprocessable("trial does not exist", "params.trial_id");
        const double N = static_cast<double>(t->length);
        const double window = p.at("window").get<double>();
        const double M = std::exp2(std::ceil(std::log2(2.0 * window + 1.0)));
        JobCost c;
        // The M × N map of one channel at a time (and 10 % for its FFT rows and the allocator),
        // its decimated copy (1500 columns) and the trial's signals (measured: 0.96 of this).
        c.bytes = 1.1 * 8.0 * M * N + 8.0 * 1500.0 * M + 8.0 * N * 16.0;
        const auto axis = app.repo.get_axis(t->axis_id);
        c.seconds = 6.0 * (axis ? axis->outputs : 1) * N * M * std::log2(M) / kFlopsPerSecond;
        c.field = "params.window";
        c.basis = "a Wigner–Ville map of " + format_number(M) + " bins × " + format_number(N) + " samples";
        return c;
      }});

  runner.add_kind(JobKind{
      "ltv_q_tuning",
      "seed 002 sec. V, Fig. 14: Ω*_LTI, WVTF α-segments, then the bandwidth profile Ω(k) tuned over learning iterations",
      ilc_job_schemas("ltv_q_tuning"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis, ref] = axis_reference_ids(app, p);
        ilc_params::ltv_q_tuning().parse(p, "params");
        return {p, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
        LtvTuningSpec spec = ilc_params::ltv_q_tuning().parse(p, "params");
        spec.search.learning = spec.learning;
        VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id);
        const LtvTuningResult r = core_call([&] {
          return ltv_q_tuning(*ar.axis.model, stage, ar.ref, spec, [&ctx](double f, const std::string& m) { return ctx.progress(f, m); });
        });
        Json segments = Json::array();
        for (const auto& s : r.profile.segments) segments.push_back({{"time_s", s.time_s}, {"bandwidth_hz", s.bandwidth_hz}, {"width_samples", s.width_samples}});
        Json candidates = Json::array();
        for (const auto& c : r.candidates) {
          candidates.push_back({{"beta_hz", c.beta_hz}, {"alpha_hz", c.alpha_hz}, {"width_samples", c.width}, {"converged", c.converged}, {"max_error", c.max_error}});
        }
        Json result = {{"lti_bandwidth_hz", r.lti_bandwidth_hz},
                       {"alpha_segments", segments_json(r.alpha_segments)},
                       {"profile", {{"type", "gaussian_ltv"}, {"beta_hz", r.profile.beta_hz}, {"segments", segments},
                                    {"smoothing_samples", r.profile.smoothing_samples}, {"support", spec.learning.support}}},
                       {"feedback_max", per_axis(r.feedback_max)},
                       {"lti_max", per_axis(r.lti_max)},
                       {"ltv_max", per_axis(r.ltv_max)},
                       {"candidates", candidates},
                       {"plots", {"errors", "profile", "wvtf", "contour", "bandwidth_search"}}};
        if (r.search) {
          Json steps = Json::array();
          for (const auto& s : r.search->steps) steps.push_back({{"bandwidth_hz", s.bandwidth_hz}, {"converged", s.converged}, {"history", history_json(s.history)}});
          result["search"] = {{"max_convergent_hz", r.search->max_convergent_hz}, {"steps", steps}};
        }
        JobOutput out{result, {}};
        const double T = ar.axis.record.sample_time_s;
        {
          VirtualStage fb = job_stage(*ar.axis.model, ctx.job().id + 1);
          out.signals.push_back({"feedback_error", fb.run({ar.ref.position, Signal::zeros(0, 1, T), std::nullopt}).e});
        }
        out.signals.push_back({"lti_error", r.lti_error});
        out.signals.push_back({"ltv_error", r.ltv_error});
        out.signals.push_back({"profile_hz", Signal(r.profile_hz, T)});
        out.signals.push_back({"ltv_feedforward", r.ltv_feedforward});
        out.signals.push_back({"reference", ar.ref.position});
        for (Eigen::Index c = 0; c < r.lti_error.channels(); ++c) {
          out.signals.push_back({"wvtf_" + std::to_string(c), wvtf_signal(wigner_ville(r.lti_error, spec.wigner_window, c), T, 1500)});
        }
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        const LtvTuningSpec spec = ilc_params::ltv_q_tuning().parse(p, "params");
        const LearningSpec& learning = spec.learning;
        const double T = app.axes.get(app.repo, p.at("axis_id"), app.limits).record.sample_time_s;
        // The bandwidth search (unless Ω*_LTI is given), then the candidate profiles (β × α × widths).
        const double steps = spec.lti_bandwidth_hz ? 0.0 : std::floor(0.5 / T / spec.search.step_hz);
        const double candidates = static_cast<double>(spec.beta_fractions.size() * spec.alpha_factors.size() * spec.alpha_widths.size()) + 2.0;
        const double window = static_cast<double>(spec.wigner_window);
        const double M = std::exp2(std::ceil(std::log2(2.0 * window + 1.0)));
        JobCost map;
        map.bytes = 1.1 * 8.0 * M * shape.samples + 8.0 * 1500.0 * M;
        map.seconds = 6.0 * shape.channels * shape.samples * M * std::log2(M) / kFlopsPerSecond;
        map.field = "params.wigner_window";
        map.basis = "Wigner–Ville maps of " + format_number(M) + " bins";
        return trials_cost(shape, (steps + candidates) * learning.iterations, 4.0, "params.iterations", learning.support) + map;
      }});

  runner.add_kind(JobKind{
      "noilc",
      "seed 003 Theorem 1: norm-optimal ILC on the virtual stage (creates and runs a session)",
      ilc_job_schemas("noilc"),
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
        Json history = Json::array();
        for (const auto& h : s.learner->history()) history.push_back({{"iteration", h.iteration}, {"rms", per_axis(h.rms)}, {"max", per_axis(h.max_abs)}});
        return JobOutput{{{"session_id", rec.id}, {"history", history}, {"status", to_string(s.learner->status())}, {"weights", weights_json},
                          {"max_u", max_u}, {"saturated_samples", saturated}},
                         {}};
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        const double iterations = ilc_params::noilc().parse(p, "params").iterations;
        return trials_cost(shape, iterations, 3.0, "params.iterations") + noilc_cost(shape, iterations, "params.iterations");
      }});
}

}  // namespace fftune::server
