#include "server/jobs/ff_jobs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/format.h"
#include "core/ff/procedures.h"
#include "core/lti/stability.h"
#include "core/metrics/metrics.h"
#include "server/app/tuning_service.h"
#include "server/app/parallel_for.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {

namespace {

constexpr std::int64_t kMaxId = std::int64_t{1} << 62;

// ---- parameters -------------------------------------------------------------------------------

std::vector<BasisTerm> terms_from(const Json& p, const std::string& key, std::vector<BasisTerm> fallback) {
  if (!p.contains(key)) return fallback;
  const std::vector<BasisTerm> terms = basis_terms_from_json(p[key], join_path("params", key));
  core_call([&] { validate(BasisSpec{terms, BasisAlignment::kPlanned}, key); });
  return terms;
}

std::pair<int, int> range_from(const Json& p, const std::string& key, std::pair<int, int> fallback) {
  if (!p.contains(key)) return fallback;
  const std::string path = join_path("params", key);
  const Json& r = p[key];
  if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer())
    throw ApiError::bad_request("must be [min, max] (integers)", path);
  const int lo = r[0].get<int>(), hi = r[1].get<int>();
  if (lo > hi) throw ApiError::bad_request("the range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is empty", path);
  return {lo, hi};
}

/// The search of the job's params, run on the job's share of the cores.
DeltaFSearchSpec search_spec_from(const Json& p, int threads = 1) {
  DeltaFSearchSpec s;
  if (threads > 1) s.parallel_for = threads_parallel_for(threads);
  std::tie(s.d_min, s.d_max) = range_from(p, "d", {s.d_min, s.d_max});
  std::tie(s.m_min, s.m_max) = range_from(p, "m", {s.m_min, s.m_max});
  std::tie(s.n_min, s.n_max) = range_from(p, "n", {s.n_min, s.n_max});
  const std::string unstable = optional_string(p, "unstable", "params").value_or("exclude");
  if (unstable == "exclude") s.unstable = UnstableCandidates::kExclude;
  else if (unstable == "reflect") s.unstable = UnstableCandidates::kReflectPoles;
  else throw ApiError::bad_request("expected exclude or reflect", "params.unstable");
  return s;
}

DeltaFInput input_kind_from(const Json& p) {
  const std::string k = optional_string(p, "input_kind", "params").value_or("snap");
  if (k == "snap") return DeltaFInput::kSnap;
  if (k == "acceleration") return DeltaFInput::kAcceleration;
  throw ApiError::bad_request("expected snap or acceleration", "params.input_kind");
}

BasisEstimator estimator_from(const Json& p) {
  const std::string e = optional_string(p, "estimator", "params").value_or("instrumental_variable");
  if (e == "instrumental_variable" || e == "iv") return BasisEstimator::kInstrumentalVariable;
  if (e == "least_squares" || e == "ls") return BasisEstimator::kLeastSquares;
  throw ApiError::bad_request("expected instrumental_variable or least_squares", "params.estimator");
}

MdiStructure mdi_structure_from(const Json& p, const std::string& field) {
  const std::string v = optional_string(p, field, "params").value_or(to_string(MdiSettings{}.structure));
  if (v == "literal") return MdiStructure::kLiteral;
  if (v == "shifted") return MdiStructure::kShifted;
  throw ApiError::bad_request("expected literal or shifted", "params." + field);
}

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

Json normalize_schedule(const Json& p, int default_iterations) {
  if (p.contains("schedule")) {
    if (!p["schedule"].is_array() || p["schedule"].empty() || p["schedule"].size() > 100)
      throw ApiError::bad_request("must be an array of 1 … 100 {reference_id, iterations}", "params.schedule");
    Json out = Json::array();
    for (std::size_t i = 0; i < p["schedule"].size(); ++i) {
      const std::string path = "params.schedule[" + std::to_string(i) + "]";
      const Json& e = p["schedule"][i];
      if (!e.is_object()) throw ApiError::bad_request("must be an object", path);
      out.push_back({{"reference_id", require_integer(e, "reference_id", path, 1, kMaxId)},
                     {"iterations", optional_integer(e, "iterations", path, 1, 1000).value_or(default_iterations)}});
    }
    return out;
  }
  return Json::array({{{"reference_id", require_integer(p, "reference_id", "params", 1, kMaxId)},
                       {"iterations", optional_integer(p, "iterations", "params", 1, 1000).value_or(default_iterations)}}});
}

LoadedSchedule load_schedule(App& app, std::int64_t axis_id, const Json& schedule) {
  LoadedSchedule s;
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    s.references.push_back(load_axis_and_reference(app, axis_id, schedule[i].at("reference_id"), "params.schedule[" + std::to_string(i) + "].reference_id"));
    s.iterations.push_back(schedule[i].at("iterations"));
  }
  return s;
}

std::int64_t require_axis(App& app, const Json& p) {
  const std::int64_t axis = require_integer(p, "axis_id", "params", 1, kMaxId);
  if (!app.repo.get_axis(axis)) throw ApiError::unprocessable("axis " + std::to_string(axis) + " does not exist", "params.axis_id");
  return axis;
}

void require_siso_parallel(const AxisView& axis, bool parallel) {
  if (axis.record.inputs != 1 || axis.record.outputs != 1)
    throw ApiError::bad_request("feedforward controllers are SISO; axis " + std::to_string(axis.record.id) + " has " +
                                    std::to_string(axis.record.inputs) + " inputs and " + std::to_string(axis.record.outputs) + " outputs",
                                "params.axis_id");
  if (parallel && axis.model->structure != FeedforwardStructure::kParallel)
    throw ApiError::bad_request("IV and MDI tuning assume parallel feedforward; axis " + std::to_string(axis.record.id) + " is serial",
                                "params.axis_id");
}

// ---- results ----------------------------------------------------------------------------------

Json fit_json(const BasisSpec& spec, const LeastSquaresFit& fit, const AxisModel& axis) {
  Json coefficients = Json::object(), errors = Json::object(), units = Json::object();
  for (std::size_t t = 0; t < spec.terms.size(); ++t) {
    const std::string name = to_string(spec.terms[t]);
    coefficients[name] = fit.coefficients(static_cast<Eigen::Index>(t));
    errors[name] = fit.standard_errors(static_cast<Eigen::Index>(t));
    units[name] = coefficient_unit(spec.terms[t], axis.input_unit, axis.output_unit);
  }
  return {{"coefficients", coefficients}, {"standard_errors", errors}, {"units", units}, {"alignment", to_string(spec.alignment)},
          {"residual_rms", fit.residual_rms}, {"target_rms", fit.target_rms}, {"condition_number", fit.condition_number},
          {"raw_condition_number", fit.raw_condition_number}};
}

Json candidate_json(const DeltaFCandidate& c) {
  return {{"d", c.d}, {"m", c.m}, {"n", c.n}, {"fit_error", std::isfinite(c.output_error_rms) ? Json(c.output_error_rms) : Json(nullptr)},
          {"equation_error", c.equation_error_rms}, {"stable", c.stable}, {"stabilized", c.stabilized}};
}

Json search_json(const DeltaFSearchResult& r) {
  Json per_d = Json::array(), per_d_eq = Json::array();
  for (const auto& c : r.best_per_d) per_d.push_back(candidate_json(c));
  for (const auto& c : r.best_equation_error_per_d) per_d_eq.push_back(candidate_json(c));
  Json best = nullptr;
  if (r.found) {
    best = candidate_json(r.best);
    best["b"] = vector_to_json(r.best_model.b);
    best["a"] = vector_to_json(r.best_model.a);
  }
  return {{"best", best}, {"per_d", per_d}, {"min_equation_error_per_d", per_d_eq},
          {"candidates_evaluated", r.candidates.size()}, {"stable_count", r.stable_count}, {"unstable_count", r.unstable_count},
          {"rank_deficient_count", r.rank_deficient_count}, {"target_rms", r.target_rms}, {"selection_rule", r.selection_rule}};
}

Json ilc_history_json(const std::vector<IlcIteration>& h) {
  Json a = Json::array();
  for (const auto& it : h) a.push_back({{"iteration", it.iteration}, {"rms", it.rms(0)}, {"max", it.max_abs(0)}});
  return a;
}

std::int64_t store_controller(App& app, JobContext& ctx, const FeedforwardController& c, const AxisView& axis, const std::string& name,
                              Json provenance, std::optional<double> fit_error) {
  provenance["job_id"] = ctx.job().id;
  provenance["job_kind"] = ctx.job().kind;
  if (fit_error && !std::isfinite(*fit_error)) fit_error.reset();
  return app.repo
      .create_controller(new_controller(c, *axis.model, axis.record.id, name, std::move(provenance), fit_error, ctx.job().id,
                                        ctx.job().stamp.created_by))
      .id;
}

void store_evaluation(App& app, JobContext& ctx, std::int64_t controller_id, std::int64_t reference_id, const Signal& e,
                      std::optional<std::int64_t> trial_id) {
  const ErrorMetrics m = error_metrics(e);
  // A run that blew up (non-finite error) is stored as +inf: it ranks last, it is not "absent".
  const auto finite_or_inf = [](double x) { return std::isfinite(x) ? x : std::numeric_limits<double>::infinity(); };
  app.repo.add_controller_evaluation(
      {controller_id, reference_id, trial_id, ctx.job().id, finite_or_inf(m.rms(0)), finite_or_inf(m.max_abs(0)), dump(error_metrics_json(e))});
}

ProgressFn progress_of(JobContext& ctx) {
  return [&ctx](double f, const std::string& m) { return ctx.progress(f, m); };
}

// ---- ILC-signal sources of ff_fit and deltaf_search -------------------------------------------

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

NormalizedTarget normalize_target(App& app, const Json& p) {
  Json n = p;
  if (p.contains("ilc_session_id")) {
    const std::int64_t id = require_integer(p, "ilc_session_id", "params", 1, kMaxId);
    const auto s = app.repo.get_ilc_session(id);
    if (!s) throw ApiError::unprocessable("ILC session " + std::to_string(id) + " does not exist", "params.ilc_session_id");
    const int iteration = static_cast<int>(optional_integer(p, "iteration", "params", 0, 100000).value_or(s->iteration));
    if (iteration > s->iteration) throw ApiError::bad_request("the session has learned " + std::to_string(s->iteration) + " iterations", "params.iteration");
    n["iteration"] = iteration;
    n["axis_id"] = s->axis_id;
    n["reference_id"] = s->reference_id;
    const auto [axis, reference] = check_axis_and_reference(app, s->axis_id, s->reference_id);
    require_siso_parallel(axis, false);
    return {n, reference.length};
  }
  const auto [axis, reference] = checked_axis_and_reference(app, p);
  require_siso_parallel(axis, false);
  if (!p.contains("target")) throw ApiError::bad_request("give ilc_session_id, or axis_id, reference_id and target", "params.target");
  if (p.contains("input"))
    throw ApiError::bad_request("explicit input arrays are not supported: the input is the planned snap or acceleration (input_kind) of "
                                "reference_id",
                                "params.input");
  const Eigen::MatrixXd t = as_channels(p["target"], "params.target", app.limits);
  if (t.cols() != 1) throw ApiError::bad_request("one channel expected", "params.target");
  if (t.rows() != reference.length)
    throw ApiError::bad_request("has " + std::to_string(t.rows()) + " samples, the reference " + std::to_string(reference.length), "params.target");
  if (t.cwiseAbs().maxCoeff() == 0.0) throw ApiError::bad_request("is identically zero: nothing to fit", "params.target");
  if (auto T = optional_number(p, "sample_time", "params"); T && std::abs(*T - axis.record.sample_time_s) > 1e-12 * *T)
    throw ApiError::bad_request("differs from the axis's sample time " + std::to_string(axis.record.sample_time_s) + " s", "params.sample_time");
  return {n, reference.length};
}

Target load_target(App& app, const Json& p) {
  if (p.contains("ilc_session_id")) {
    const std::int64_t id = p.at("ilc_session_id");
    const int iteration = p.at("iteration");
    const auto s = app.repo.get_ilc_session(id);
    if (!s) throw ApiError::not_found("ILC session " + std::to_string(id) + " was deleted");
    auto u = app.repo.get_ilc_signal(id, iteration);
    if (!u) throw ApiError::not_found("ILC session " + std::to_string(id) + " has no signal for iteration " + std::to_string(iteration));
    return {load_axis_and_reference(app, s->axis_id, s->reference_id), std::move(*u),
            {{"ilc_session_id", id}, {"iteration", iteration}, {"reference_id", s->reference_id}}};
  }
  AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
  Signal t(as_channels(p.at("target"), "params.target", app.limits), ar.axis.record.sample_time_s);
  const std::int64_t ref = p.at("reference_id");
  return {std::move(ar), std::move(t), {{"reference_id", ref}, {"target", "given in the job's parameters"}}};
}


// The explicit form of deltaf_search (DESIGN.md): target and input arrays with their sample time,
// no axis — a search result without a stored controller.
bool is_explicit_search(const Json& p) { return p.contains("input") && !p.contains("reference_id") && !p.contains("ilc_session_id"); }

struct ExplicitSearch {
  Signal target, input;
};

ExplicitSearch explicit_search(const Json& p, const InputLimits& limits) {
  for (const char* key : {"axis_id", "base_controller_id"})
    if (p.contains(key))
      throw ApiError::bad_request("the explicit form (target and input arrays) has no axis; give reference_id instead of input to use an axis",
                                  join_path("params", key));
  const double T = require_sample_time(p, "sample_time", "params");
  const Eigen::MatrixXd t = as_channels(require_field(p, "target", "params"), "params.target", limits);
  const Eigen::MatrixXd x = as_channels(require_field(p, "input", "params"), "params.input", limits);
  if (t.cols() != 1) throw ApiError::bad_request("one channel expected", "params.target");
  if (x.cols() != 1) throw ApiError::bad_request("one channel expected", "params.input");
  if (x.rows() != t.rows())
    throw ApiError::bad_request("has " + std::to_string(x.rows()) + " samples, the target " + std::to_string(t.rows()), "params.input");
  if (t.size() == 0 || t.cwiseAbs().maxCoeff() == 0.0) throw ApiError::bad_request("is empty or identically zero: nothing to fit", "params.target");
  if (x.cwiseAbs().maxCoeff() == 0.0) throw ApiError::bad_request("is identically zero: nothing can be fitted", "params.input");
  input_kind_from(p);
  return {Signal(t, T), Signal(x, T)};
}

// ---- costs (server/jobs/job_cost.h) -------------------------------------------------------------

JobCost deltaf_cost(const Json& p, double samples, int threads) {
  const DeltaFSearchCost d = deltaf_search_cost(search_spec_from(p), static_cast<Eigen::Index>(samples), threads);
  JobCost c;
  c.bytes = d.bytes;
  c.seconds = d.flops / kFlopsPerSecond;
  c.field = "params.d";
  c.basis = "ΔF search over " + std::to_string(d.columns) + " regressor columns of " + format_number(samples) + " samples";
  return c;
}

/// The shape of an ff_fit / deltaf_search target: an ILC session's reference, or the axis and
/// reference given, or (explicit form) the target array alone.
JobShape target_shape(App& app, const Json& p) {
  if (p.contains("ilc_session_id")) {
    const auto s = app.repo.get_ilc_session(p.at("ilc_session_id"));
    if (!s) throw ApiError::unprocessable("ILC session does not exist", "params.ilc_session_id");
    return job_shape(app, s->axis_id, s->reference_id);
  }
  if (p.contains("axis_id")) return job_shape(app, p.at("axis_id"), p.at("reference_id"));
  return explicit_shape(static_cast<double>(p.at("target").size()));
}

// ---- the kinds ---------------------------------------------------------------------------------

JobKind pipeline_kind(App& app) {
  return JobKind{
      "pipeline",
      "seed 000's whole procedure: learn ILC, fit acc/jerk/snap, learn the residual with it applied, search ΔF, evaluate",
      ff_job_schemas("pipeline"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis_view, reference] = checked_axis_and_reference(app, p);
        const std::int64_t axis = axis_view.record.id;
        require_siso_parallel(axis_view, false);
        Json n = p;
        n["ilc_iterations"] = optional_integer(p, "ilc_iterations", "params", 1, 100).value_or(8);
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
        const double margin = optional_number(p, "pole_margin", "params").value_or(kDeltaFPoleMargin);
        if (!(margin >= 0.0 && margin < 1.0)) throw ApiError::bad_request("must be in [0, 1)", "params.pole_margin");
        n["pole_margin"] = margin;
        n["pad_references"] = optional_bool(p, "pad_references", "params").value_or(true);
        terms_from(p, "terms", {});
        input_kind_from(p);
        if (const auto sel = optional_string(p, "deltaf_selection", "params"); sel && *sel != "minimum" && *sel != "first_flat")
          throw ApiError::bad_request("expected minimum or first_flat", "params.deltaf_selection");
        core_call([&] { validate(search_spec_from(p), reference.length); });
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
        PipelineSpec spec;
        spec.ilc.max_iterations = p.at("ilc_iterations");
        spec.basis.terms = terms_from(p, "terms", spec.basis.terms);
        spec.deltaf_input = input_kind_from(p);
        spec.search = search_spec_from(p, app.compute_threads);
        spec.search.keep_going = [&ctx] { return ctx.keep_going(); };
        spec.search.pole_margin = p.at("pole_margin");
        spec.pad_references = p.at("pad_references").get<bool>();
        spec.deltaf_selection = optional_string(p, "deltaf_selection", "params").value_or("minimum") == "first_flat" ? DeltaFSelection::kFirstFlat
                                                                                                         : DeltaFSelection::kMinimum;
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
          const Signal& input = ar.ref.derivative(spec.deltaf_input == DeltaFInput::kSnap ? 4 : 2);
          out.signals.push_back({"deltaf_output", r.search.best_model.apply(input)});
        }
        out.signals.push_back({"reference", ar.ref.position});
        out.result = {{"stages", stages},
                      {"reference_ids", ref_ids},
                      {"basis", fit_json(spec.basis, r.basis_fit, *ar.axis.model)},
                      {"coefficients", fit_json(spec.basis, r.basis_fit, *ar.axis.model)["coefficients"]},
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
                      {"deltaf_selection", to_string(spec.deltaf_selection)},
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

JobKind ff_fit_kind(App& app) {
  return JobKind{
      "ff_fit",
      "seed 000 eq. 13–15: least squares of an ILC signal on the planned derivatives (QR), with standard errors and conditioning",
      ff_job_schemas("ff_fit"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        Json n = normalize_target(app, p).params;
        terms_from(p, "terms", {});
        return {n, n.at("axis_id").get<std::int64_t>()};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const Target t = load_target(app, p);
        BasisSpec spec;
        spec.terms = terms_from(p, "terms", spec.terms);
        std::vector<std::string> names;
        for (BasisTerm b : spec.terms) names.push_back(to_string(b));
        const LeastSquaresFit fit = core_call([&] {
          require_compatible(t.ar.ref.position, t.signal, "target");
          return least_squares(basis_regressor(t.ar.ref, spec, 0), t.signal.channel(0), names, "reference");
        });
        const FeedforwardController c = FeedforwardController::basis(spec, fit.coefficients, t.ar.axis.record.sample_time_s);
        const std::int64_t id = store_controller(app, ctx, c, t.ar.axis, "basis fit (job " + std::to_string(ctx.job().id) + ")", t.provenance, fit.residual_rms);
        Json result = fit_json(spec, fit, *t.ar.axis.model);
        result["controller_id"] = id;
        result["plots"] = {"basis_fit"};
        const double T = t.ar.axis.record.sample_time_s;
        return JobOutput{result, {{"ilc_signal", t.signal}, {"basis_fit", Signal(t.signal.samples() - Eigen::MatrixXd(fit.residual), T)}}};
      },
      [&app](const Json& p) {
        const JobShape shape = target_shape(app, p);
        JobCost c;
        c.bytes = 8.0 * shape.samples * 3.0 * (5.0 + 4.0);  // regressor, its QR, target, residual
        c.seconds = 4.0 * shape.samples * 25.0 / kFlopsPerSecond;
        c.field = "params.reference_id";
        c.basis = "a least-squares fit over " + format_number(shape.samples) + " samples";
        return c;
      }};
}

JobKind deltaf_kind(App& app) {
  return JobKind{
      "deltaf_search",
      "seed 000 sec. V-B, VII: exhaustive (d, m, n) search of ΔF(z) = z^d B/A fitted to a residual ILC signal; stable candidates ranked by output error",
      ff_job_schemas("deltaf_search"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        if (is_explicit_search(p)) {
          const ExplicitSearch e = explicit_search(p, app.limits);
          core_call([&] { validate(search_spec_from(p), e.target.length()); });
          return {p, std::nullopt};
        }
        const auto [n, reference_length] = normalize_target(app, p);
        input_kind_from(p);
        core_call([&] { validate(search_spec_from(p), reference_length); });
        if (p.contains("base_controller_id")) {
          const std::int64_t id = require_integer(p, "base_controller_id", "params", 1, kMaxId);
          const auto c = app.repo.get_controller(id);
          if (!c) throw ApiError::unprocessable("controller " + std::to_string(id) + " does not exist", "params.base_controller_id");
          if (c->kind != "basis") throw ApiError::bad_request("must be a basis controller (planned derivatives), not " + c->kind, "params.base_controller_id");
          if (c->axis_id != n.at("axis_id").get<std::int64_t>()) throw ApiError::bad_request("belongs to another axis", "params.base_controller_id");
        }
        return {n, n.at("axis_id").get<std::int64_t>()};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        if (is_explicit_search(p)) {
          const ExplicitSearch e = explicit_search(p, app.limits);
          DeltaFSearchSpec spec = search_spec_from(p, app.compute_threads);
          spec.keep_going = [&ctx] { return ctx.keep_going(); };
          const DeltaFSearchResult r = core_call([&] { return search_deltaf(e.target, e.input, input_kind_from(p), spec); });
          JobOutput out;
          out.signals.push_back({"target", e.target});
          if (r.found) out.signals.push_back({"deltaf_output", r.best_model.apply(e.input)});
          out.result = search_json(r);
          out.result["plots"] = {"deltaf_per_d", "deltaf_fit"};
          return out;
        }
        Target t = load_target(app, p);
        // On a base controller ΔF fits what the base leaves: the learned signal of a session that
        // ran on top of that very controller is that already; any other signal has the base's
        // feedforward for the reference subtracted (it was fitted whole before: a controller
        // 3.6 × worse than the base alone).
        std::string fitted = "the learned signal";
        if (p.contains("base_controller_id")) {
          const std::int64_t base_id = p.at("base_controller_id");
          const auto base = app.repo.get_controller(base_id);
          if (!base) throw ApiError::not_found("controller " + std::to_string(base_id) + " was deleted");
          std::optional<std::int64_t> session_base;
          if (p.contains("ilc_session_id")) {
            if (const auto session = app.repo.get_ilc_session(p.at("ilc_session_id"))) {
              const Json settings = Json::parse(session->settings_json);
              if (settings.contains("base_controller_id")) session_base = settings.at("base_controller_id").get<std::int64_t>();
            }
          }
          if (session_base == base_id) {
            fitted = "the learned signal of ILC session " + std::to_string(p.at("ilc_session_id").get<std::int64_t>()) +
                     ", which ran on top of controller " + std::to_string(base_id) + ": the residual it leaves";
          } else {
            const Signal u_base = core_call([&] { return load_controller(app, *base).feedforward(t.ar.ref); });
            t.signal = Signal(t.signal.samples() - u_base.samples(), t.signal.sample_time_s());
            fitted = "the learned signal minus controller " + std::to_string(base_id) + "'s feedforward: the residual it leaves";
          }
        }
        const DeltaFInput kind = input_kind_from(p);
        DeltaFSearchSpec spec = search_spec_from(p, app.compute_threads);
        spec.keep_going = [&ctx] { return ctx.keep_going(); };
        const DeltaFSearchResult r = core_call([&] { return search_deltaf(t.signal, t.ar.ref.derivative(kind == DeltaFInput::kSnap ? 4 : 2), kind, spec); });
        if (!ctx.progress(0.9, "search done")) throw Cancelled();
        Json result = search_json(r);
        result["fitted"] = fitted;
        JobOutput out;
        out.signals.push_back({"target", t.signal});
        if (r.found) out.signals.push_back({"deltaf_output", r.best_model.apply(t.ar.ref.derivative(kind == DeltaFInput::kSnap ? 4 : 2))});
        if (p.contains("base_controller_id") && r.found) {
          const auto base = app.repo.get_controller(p.at("base_controller_id"));
          if (!base) throw ApiError::not_found("controller " + std::to_string(p.at("base_controller_id").get<std::int64_t>()) + " was deleted");
          const FeedforwardController b = controller_from_record(*base, std::nullopt);
          const FeedforwardController c = FeedforwardController::basis_deltaf(b.basis_spec(), b.coefficients(), r.best_model);
          Json prov = t.provenance;
          prov["base_controller_id"] = base->id;
          result["controller_id"] = store_controller(app, ctx, c, t.ar.axis, "basis + ΔF (job " + std::to_string(ctx.job().id) + ")", prov,
                                                     r.best.output_error_rms);
        }
        result["plots"] = {"deltaf_per_d", "deltaf_fit"};
        out.result = result;
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = target_shape(app, p);
        JobCost data;
        // Explicit arrays arrive in the params: their text and DOM as the worker reads them and
        // their copies as signals (measured 380 B a sample); otherwise the target, the
        // reference's derivatives and the best output.
        data.bytes = 8.0 * shape.samples * (p.contains("input") ? 64.0 : 16.0);
        data.field = p.contains("input") ? "params.target" : "params.reference_id";
        data.basis = "the target and input of " + format_number(shape.samples) + " samples";
        return deltaf_cost(p, shape.samples, app.compute_threads) + data;
      }};
}

JobKind evaluate_kind(App& app) {
  return JobKind{
      "evaluate",
      "run a controller's feedforward on one or more references on the virtual stage; stores the trials and the evaluations",
      ff_job_schemas("evaluate"),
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
        out.result = {{"controller_id", c->id}, {"evaluations", evaluations}, {"plots", {"errors"}}};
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

Json tuning_history_json(const std::vector<TuningIteration>& h, const LoadedSchedule& s) {
  Json a = Json::array();
  for (const auto& it : h) {
    a.push_back({{"iteration", it.iteration}, {"reference_id", s.references[static_cast<std::size_t>(it.reference_index)].reference.id},
                 {"rms", it.rms}, {"max", it.max_abs}, {"theta", vector_to_json(it.theta)}, {"condition_number", it.condition_number}});
  }
  return a;
}

JobKind tuning_kind(App& app, TuningMethod method) {
  const bool mdi = method == TuningMethod::kMdi;
  return JobKind{
      mdi ? "mdi_ilc" : "iv_tuning",
      mdi ? "seed 003 Procedure 1: model-data integrated ILC (C_mb from the nominal model, FIR θ by instrumental variables), task by task"
          : "seed 001 Procedure 1: iterative feedforward tuning of the basis θ with bootstrapped instrumental variables, task by task",
      ff_job_schemas(mdi ? "mdi_ilc" : "iv_tuning"),
      [&app, mdi](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t axis = require_axis(app, p);
        Json n = p;
        n["schedule"] = normalize_schedule(p, 8);
        n.erase("reference_id");
        n.erase("iterations");
        const LoadedSchedule s = load_schedule(app, axis, n["schedule"]);
        require_siso_parallel(s.references.front().axis, true);
        estimator_from(p);
        if (mdi) {
          MdiSettings m{static_cast<int>(optional_integer(p, "taps", "params", 1, 64).value_or(4)), optional_number(p, "we", "params").value_or(1.0),
                        optional_number(p, "wu", "params").value_or(0.0), optional_number(p, "wdu", "params").value_or(0.0)};
          core_call([&] { validate(m); });
          mdi_structure_from(p, "structure");
        } else {
          terms_from(p, "terms", {});
          optional_integer(p, "bootstrap_iterations", "params", 1, 100);
        }
        if (auto u = optional_number(p, "u_limit", "params"); u && !(*u > 0)) throw ApiError::bad_request("must be > 0", "params.u_limit");
        return {n, axis};
      },
      [&app, method, mdi](JobContext& ctx) {
        const Json& p = ctx.params();
        const LoadedSchedule s = load_schedule(app, p.at("axis_id"), p.at("schedule"));
        const AxisView& axis = s.references.front().axis;
        TuningSpec spec;
        spec.method = method;
        spec.iv.estimator = spec.mdi.estimator = estimator_from(p);
        spec.iv.terms = terms_from(p, "terms", spec.iv.terms);
        spec.iv.bootstrap_iterations = static_cast<int>(optional_integer(p, "bootstrap_iterations", "params", 1, 100).value_or(10));
        spec.mdi = MdiSettings{static_cast<int>(optional_integer(p, "taps", "params", 1, 64).value_or(4)), optional_number(p, "we", "params").value_or(1.0),
                               optional_number(p, "wu", "params").value_or(0.0), optional_number(p, "wdu", "params").value_or(0.0),
                               spec.mdi.estimator, mdi_structure_from(p, "structure")};
        spec.u_limit = optional_number(p, "u_limit", "params").value_or(1e300);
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
        Json prov = {{"schedule", p.at("schedule")}, {"estimator", to_string(spec.iv.estimator)}};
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
        const double theta = mdi ? static_cast<double>(optional_integer(p, "taps", "params", 1, 64).value_or(4))
                                 : static_cast<double>(p.contains("terms") ? p["terms"].size() : 4);
        JobCost estimator;
        estimator.bytes = 8.0 * shape.samples * 4.0 * theta;
        estimator.seconds = tasks * shape.samples * 8.0 * theta * theta / kFlopsPerSecond;
        return trials_cost(shape, 2.0 * tasks, 3.0, "params.schedule") + estimator;
      }};
}

JobKind compare_kind(App& app) {
  return JobKind{
      "compare",
      "seed 003 Tables 1–2: several feedforward methods on one schedule of references, RMS and max error per iteration",
      ff_job_schemas("compare"),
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
        optional_bool(p, "noilc_within_range", "params");
        mdi_structure_from(p, "mdi_structure");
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
        CompareSpec spec;
        spec.methods = p.at("methods").get<std::vector<std::string>>();
        spec.noilc = NoilcWeights{optional_number(p, "we", "params").value_or(1.0), optional_number(p, "wu", "params").value_or(0.0),
                                  optional_number(p, "wdu", "params").value_or(0.0)};
        spec.mdi_taps = static_cast<int>(optional_integer(p, "taps", "params", 1, 64).value_or(4));
        spec.mdi_structure = mdi_structure_from(p, "mdi_structure");
        spec.noilc_within_range = optional_bool(p, "noilc_within_range", "params").value_or(true);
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

JobKind tuning_run_kind(App& app) {
  return JobKind{
      "tuning_run",
      "run a tuning session's tasks on the virtual stage (POST /tuning-sessions/{id}/run)",
      ff_job_schemas("tuning_run"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "session_id", "params", 1, kMaxId);
        const auto s = app.repo.get_tuning_session(id);
        if (!s) throw ApiError::unprocessable("tuning session " + std::to_string(id) + " does not exist", "params.session_id");
        if (s->stage != "sim") throw ApiError::bad_request("only sessions on the virtual stage (stage sim) can be run", "params.session_id");
        if (s->status != "waiting_for_trial") throw ApiError::conflict("tuning session " + std::to_string(id) + " is " + s->status);
        Json n = {{"session_id", id}, {"schedule", normalize_schedule(p, 5)}, {"start_iteration", s->iteration}};
        load_schedule(app, s->axis_id, n["schedule"]);
        return {n, s->axis_id};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const std::int64_t id = p.at("session_id");
        LoadedTuning s = load_tuning(app, id);
        const LoadedSchedule schedule = load_schedule(app, s.record.axis_id, p.at("schedule"));
        // A re-queued run (after a restart) skips the tasks already stored.
        const int done = s.record.iteration - p.at("start_iteration").get<int>();
        app.repo.set_tuning_session_status(id, "running", "tasks on the virtual stage (job " + std::to_string(ctx.job().id) + ")");
        s.record.status = "running";
        VirtualStage stage = job_stage(*s.axis.model, ctx.job().id);
        int task = 0, total = 0;
        for (int it : schedule.iterations) total += it;
        std::string outcome = "completed";
        try {
          for (std::size_t e = 0; e < schedule.references.size() && s.record.status == "running"; ++e) {
            const AxisAndReference& ar = schedule.references[e];
            for (int i = 0; i < schedule.iterations[e] && s.record.status == "running"; ++i, ++task) {
              if (task < done) continue;
              Signal u = Signal::zeros(0, 1, 1.0);
              try {
                u = tuning_feedforward(app, s, ar.reference, "params.schedule", OverLimit::kMarkDiverged);
              } catch (const ApiError& err) {
                if (err.status() != 409) throw;
                outcome = err.what();
                s.record.status = "diverged";
                break;
              }
              const std::uint64_t seed = s.axis.model->simulator.seed * 1000003ull + static_cast<std::uint64_t>(id) * 10007ull +
                                         static_cast<std::uint64_t>(s.record.iteration);
              const TrialSignals t = stage.run({ar.ref.position, u, seed});
              const TrialContext tc{ar.axis.record, *ar.axis.model, &ar.reference, app.limits};
              storage::NewTrial trial = trial_from_simulation(t, tc, {{"stage", "sim"}, {"seed", seed}, {"job_id", ctx.job().id}});
              trial.created_by = ctx.job().stamp.created_by;
              learn_from_task(app, s, ar.reference, t, std::move(trial));
              if (!ctx.progress(static_cast<double>(task + 1) / total, "task " + std::to_string(task + 1))) throw Cancelled();
            }
          }
        } catch (const Cancelled&) {
          if (!ctx.stopping()) app.repo.set_tuning_session_status(id, "waiting_for_trial", "");
          throw;
        }
        if (s.record.status == "running") app.repo.set_tuning_session_status(id, "waiting_for_trial", "");
        const auto rec = app.repo.get_tuning_session(id);
        Json result = tuning_session_to_json(*rec, app.repo.list_tuning_tasks(id));
        result["outcome"] = outcome;
        result["session_id"] = id;
        result["plots"] = {"iterations"};
        return JobOutput{result, {}};
      },
      [&app](const Json& p) {
        const auto session = app.repo.get_tuning_session(p.at("session_id"));
        if (!session) throw ApiError::unprocessable("tuning session does not exist", "params.session_id");
        double tasks = 0.0;
        const JobShape shape = schedule_shape(app, session->axis_id, p.at("schedule"), tasks);
        JobCost estimator;  // as iv_tuning and mdi_ilc, with θ of at most 64 parameters
        estimator.bytes = 8.0 * shape.samples * 4.0 * static_cast<double>(Json::parse(session->theta_json).size());
        estimator.seconds = tasks * shape.samples * 8.0 * 64.0 * 64.0 / kFlopsPerSecond;
        return trials_cost(shape, tasks, 3.0, "params.schedule") + estimator;
      }};
}

}  // namespace

void register_ff_jobs(JobRunner& runner, App& app) {
  runner.add_kind(tuning_run_kind(app));
  runner.add_kind(pipeline_kind(app));
  runner.add_kind(ff_fit_kind(app));
  runner.add_kind(deltaf_kind(app));
  runner.add_kind(evaluate_kind(app));
  runner.add_kind(tuning_kind(app, TuningMethod::kIvBasis));
  runner.add_kind(tuning_kind(app, TuningMethod::kMdi));
  runner.add_kind(compare_kind(app));
}

}  // namespace fftune::server
