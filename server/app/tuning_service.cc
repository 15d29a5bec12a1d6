#include "server/app/tuning_service.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/metrics/metrics.h"
#include "server/http/problem.h"
#include "server/json/controller_json.h"
#include "server/json/enum_names.h"
#include "server/json/reference_json.h"

namespace fftune::server {

namespace {

Eigen::VectorXd vector_of(const std::string& json) { return as_vector(Json::parse(json), "theta", std::numeric_limits<std::int64_t>::max()); }

}  // namespace

Json normalize_tuning_parameters(const Json& body, const AxisView& axis) {
  for (const auto& [key, value] : body.items()) {
    static const std::vector<std::string> known{"method", "stage", "terms", "estimator", "bootstrap_iterations", "taps", "we", "wu", "wdu",
                                                "u_limit", "max_tasks", "divergence_growth"};
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ApiError::bad_request("unknown field; known: method, stage, terms, estimator, bootstrap_iterations, taps, we, wu, wdu, u_limit, "
                                  "max_tasks, divergence_growth",
                                  key);
  }
  if (axis.record.inputs != 1 || axis.record.outputs != 1)
    throw ApiError::bad_request("iterative feedforward tuning is SISO; this axis has " + std::to_string(axis.record.inputs) + " inputs", "axis");
  if (axis.model->structure != FeedforwardStructure::kParallel)
    throw ApiError::bad_request("iterative feedforward tuning assumes parallel feedforward; this axis is serial", "axis");
  Json p;
  p["method"] = optional_string(body, "method", "").value_or("iv");
  if (p["method"] != "iv" && p["method"] != "basis" && p["method"] != "mdi") throw ApiError::bad_request("expected iv, basis or mdi", "method");
  p["stage"] = optional_string(body, "stage", "").value_or("sim");
  if (p["stage"] != "sim" && p["stage"] != "lab") throw ApiError::bad_request("expected sim or lab", "stage");
  const std::string estimator = optional_string(body, "estimator", "").value_or("instrumental_variable");
  if (estimator != "instrumental_variable" && estimator != "least_squares")
    throw ApiError::bad_request("expected instrumental_variable or least_squares", "estimator");
  p["estimator"] = estimator;
  if (p["method"] == "mdi") {
    p["taps"] = optional_integer(body, "taps", "", 1, 64).value_or(4);
    p["we"] = optional_number(body, "we", "").value_or(1.0);
    p["wu"] = optional_number(body, "wu", "").value_or(0.0);
    p["wdu"] = optional_number(body, "wdu", "").value_or(0.0);
    if (!(p["we"].get<double>() > 0)) throw ApiError::bad_request("must be > 0", "we");
    if (p["wu"].get<double>() < 0) throw ApiError::bad_request("must be ≥ 0", "wu");
    if (p["wdu"].get<double>() < 0) throw ApiError::bad_request("must be ≥ 0", "wdu");
  } else {
    const std::vector<std::string> fallback = p["method"] == "basis" ? std::vector<std::string>{"position", "velocity", "acceleration", "jerk"}
                                                                      : std::vector<std::string>{"velocity", "acceleration", "jerk", "snap"};
    const Json terms = body.contains("terms") ? body["terms"] : Json(fallback);
    try {
      validate(BasisSpec{basis_terms_from_json(terms, "terms"), BasisAlignment::kBackwardDifference}, "terms");
    } catch (const InvalidArgument& e) {
      throw ApiError::bad_request(e.reason(), "terms");
    }
    p["terms"] = terms;
    p["bootstrap_iterations"] = optional_integer(body, "bootstrap_iterations", "", 1, 100).value_or(10);
  }
  const auto u_limit = optional_number(body, "u_limit", "");
  if (u_limit && !(*u_limit > 0)) throw ApiError::bad_request("must be > 0", "u_limit");
  if (!u_limit && p["stage"] == "lab")
    throw ApiError::bad_request("required on the lab stage: the largest |u_ff| (" + axis.model->input_unit + ") the rig may be given", "u_limit");
  p["u_limit"] = u_limit ? Json(*u_limit) : Json(nullptr);
  p["max_tasks"] = optional_integer(body, "max_tasks", "", 1, 10000).value_or(50);
  p["divergence_growth"] = optional_number(body, "divergence_growth", "").value_or(3.0);
  if (!(p["divergence_growth"].get<double>() > 1)) throw ApiError::bad_request("must be > 1", "divergence_growth");
  return p;
}

TuningSpec tuning_spec_from_json(const Json& p) {
  TuningSpec s;
  s.method = tuning_method_from_string(p.at("method"));
  const std::string stored = p.at("estimator");
  const auto e = names::estimators().find(stored);
  if (!e) throw std::invalid_argument("the stored estimator \"" + stored + "\" is not " + names::estimators().joined());
  s.iv.estimator = s.mdi.estimator = *e;
  if (s.method == TuningMethod::kMdi) {
    s.mdi.taps = p.at("taps");
    s.mdi.we = p.at("we");
    s.mdi.wu = p.at("wu");
    s.mdi.wdu = p.at("wdu");
  } else {
    s.iv.terms = basis_terms_from_json(p.at("terms"), "terms");
    s.iv.bootstrap_iterations = p.at("bootstrap_iterations");
  }
  if (p.at("u_limit").is_number()) s.u_limit = p["u_limit"];
  return s;
}

LoadedTuning load_tuning(App& app, std::int64_t id) {
  const auto rec = app.repo.get_tuning_session(id);
  if (!rec) throw ApiError::not_found("tuning session " + std::to_string(id) + " does not exist");
  LoadedTuning s{*rec, app.axes.get(app.repo, rec->axis_id, app.limits), nullptr};
  const Json p = Json::parse(rec->settings_json);
  s.tuner = std::make_unique<IterativeTuner>(*s.axis.model, tuning_spec_from_json(p));
  std::vector<TuningIteration> history;
  for (const auto& t : app.repo.list_tuning_tasks(id)) {
    const Json m = Json::parse(t.metrics_json);
    history.push_back({t.iteration, static_cast<int>(t.reference_id), m.at("rms"), m.at("max"), vector_of(t.theta_json),
                       m.value("condition_number", 0.0)});
  }
  s.tuner->restore(vector_of(rec->theta_json), std::move(history));
  return s;
}

Signal tuning_feedforward(App& app, LoadedTuning& s, const storage::ReferenceRecord& ref, const std::string& field, OverLimit over_limit) {
  require_reference_fits(ref, s.axis.record, field);
  Signal u = Signal::zeros(0, 1, 1.0);
  try {
    u = s.tuner->controller().feedforward(reference_from_record(ref));
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), field);
  }
  const double peak = u.length() ? u.samples().cwiseAbs().maxCoeff() : 0.0;
  const double limit = s.tuner->spec().u_limit;
  if (!(peak <= limit)) {
    const std::string reason = "the feedforward for reference " + std::to_string(ref.id) + " would reach " + std::to_string(peak) + " " +
                               s.axis.model->input_unit + ", above u_limit " + std::to_string(limit);
    if (over_limit == OverLimit::kRefuse) {
      throw ApiError::conflict("tuning session " + std::to_string(s.record.id) + ": " + reason +
                               "; the session is unchanged (POST /api/v1/tuning-sessions/" + std::to_string(s.record.id) +
                               "/stop ends it, or run another reference)");
    }
    if (s.record.status == "waiting_for_trial") app.repo.set_tuning_session_status(s.record.id, "diverged", reason);
    throw ApiError::conflict("tuning session " + std::to_string(s.record.id) + ": " + reason + "; the session is marked diverged");
  }
  return u;
}

std::int64_t learn_from_task(App& app, LoadedTuning& s, const storage::ReferenceRecord& ref, const TrialSignals& signals,
                             storage::NewTrial trial) {
  if (s.record.status != "waiting_for_trial" && s.record.status != "running")
    throw ApiError::conflict("tuning session " + std::to_string(s.record.id) + " is " + s.record.status + ", not waiting for a trial");
  const Eigen::VectorXd theta = s.tuner->theta();
  const int iteration = s.record.iteration;
  try {
    s.tuner->submit(signals, static_cast<int>(ref.id));
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), e.field() == "r" || e.field() == "y" || e.field() == "e" ? "signals." + e.field() : e.field());
  }
  const TuningIteration& last = s.tuner->history().back();
  const Json p = Json::parse(s.record.settings_json);
  std::string status = s.record.status == "running" ? "running" : "waiting_for_trial", reason;
  // The one divergence rule (core: judge_last_task), as on the virtual stage.
  const TaskVerdict verdict = judge_last_task(s.tuner->history(), p.at("divergence_growth").get<double>());
  if (verdict.diverged) {
    status = "diverged";
    reason = verdict.reason;
  } else if (iteration + 1 >= p.at("max_tasks").get<int>()) {
    status = "stopped";
    reason = "max_tasks reached";
  }
  Json applied = Json::parse(trial.applied_json.empty() ? "{}" : trial.applied_json);
  applied["tuning_session_id"] = s.record.id;
  applied["iteration"] = iteration;
  trial.applied_json = dump(applied);
  trial.reference_id = ref.id;
  if (trial.created_by.empty()) throw std::logic_error("learn_from_task: the trial's created_by is not set");
  storage::TuningStep step;
  step.expected_iteration = iteration;
  step.trial = std::move(trial);
  step.task_theta_json = dump(vector_to_json(theta));
  step.metrics_json = dump({{"rms", last.rms}, {"max", last.max_abs}, {"condition_number", last.condition_number}});
  // After a divergence the session goes back to the θ of the task the verdict names.
  const Eigen::VectorXd next = verdict.diverged ? s.tuner->history()[verdict.restore].theta : s.tuner->theta();
  step.next_theta_json = dump(vector_to_json(next));
  step.status = status;
  step.status_reason = reason;
  std::int64_t trial_id = 0;
  try {
    trial_id = app.repo.record_tuning_step(s.record.id, step);
  } catch (const storage::StorageError& e) {
    if (e.kind() == storage::StorageError::Kind::kConflict) throw ApiError::conflict(e.what());
    throw;
  }
  if (verdict.diverged) s.tuner->restore(next, s.tuner->history());
  s.record.iteration = iteration + 1;
  s.record.status = status;
  s.record.status_reason = reason;
  s.record.theta_json = step.next_theta_json;
  return trial_id;
}

Json tuning_session_to_json(const storage::TuningSessionRecord& s, const std::vector<storage::TuningTaskRecord>& tasks) {
  Json history = Json::array();
  for (const auto& t : tasks) {
    const Json m = Json::parse(t.metrics_json);
    history.push_back({{"iteration", t.iteration}, {"reference_id", t.reference_id}, {"trial_id", t.trial_id}, {"rms", m.at("rms")},
                       {"max", m.at("max")}, {"condition_number", m.value("condition_number", 0.0)}, {"theta", Json::parse(t.theta_json)}});
  }
  return {{"id", s.id},
          {"axis_id", s.axis_id},
          {"method", s.method},
          {"stage", s.stage},
          {"parameters", Json::parse(s.settings_json)},
          {"status", s.status},
          {"status_reason", s.status_reason},
          {"iteration", s.iteration},
          {"theta", Json::parse(s.theta_json)},
          {"history", history},
          {"created_at", s.stamp.created_at},
          {"created_by", s.stamp.created_by},
          {"updated_at", s.updated_at}};
}

}  // namespace fftune::server
