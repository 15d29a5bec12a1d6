#include "server/jobs/ff_job_support.h"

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
#include "server/json/enum_names.h"
#include "server/json/ilc_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ff_jobs {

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
DeltaFSearchSpec search_spec_from(const Json& p, int threads, DeltaFSearchSpec start) {
  DeltaFSearchSpec s = std::move(start);
  if (threads > 1) s.parallel_for = threads_parallel_for(threads);
  std::tie(s.d_min, s.d_max) = range_from(p, "d", {s.d_min, s.d_max});
  std::tie(s.m_min, s.m_max) = range_from(p, "m", {s.m_min, s.m_max});
  std::tie(s.n_min, s.n_max) = range_from(p, "n", {s.n_min, s.n_max});
  s.unstable = names::name_from(names::unstable_candidates(), p, "unstable", UnstableCandidates::kExclude);
  return s;
}

DeltaFInput input_kind_from(const Json& p) { return names::name_from(names::deltaf_inputs(), p, "input_kind", DeltaFInput::kSnap); }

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
  return {{"d", c.d}, {"m", c.m}, {"n", c.n}, {"fit_error", number_or_null(c.output_error_rms)},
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

// The explicit form of deltaf_search: target and input arrays with their sample time,
// no axis — a search result without a stored controller.
bool is_explicit_search(const Json& p) { return p.contains("input") && !p.contains("reference_id") && !p.contains("ilc_session_id"); }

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

Json tuning_history_json(const std::vector<TuningIteration>& h, const LoadedSchedule& s) {
  Json a = Json::array();
  for (const auto& it : h) {
    a.push_back({{"iteration", it.iteration}, {"reference_id", s.references[static_cast<std::size_t>(it.reference_index)].reference.id},
                 {"rms", it.rms}, {"max", it.max_abs}, {"theta", vector_to_json(it.theta)}, {"condition_number", it.condition_number}});
  }
  return a;
}

}  // namespace fftune::server::ff_jobs
