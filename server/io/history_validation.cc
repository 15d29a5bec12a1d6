#include "server/io/history_validation.h"

#include <cmath>
#include <optional>
#include <set>
#include <string>

#include "core/common/checks.h"
#include "server/http/problem.h"
#include "server/jobs/job_schemas.h"
#include "server/json/axis_json.h"
#include "server/json/controller_json.h"
#include "server/json/enum_names.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

using storage::Id;

[[noreturn]] void refuse(const std::string& record, Id id, const std::string& field, const std::string& why) {
  throw HistoryArchiveError(record + " " + std::to_string(id) + ": " + field + ": " + why + " (the API would refuse it; nothing was imported)");
}

void one_of(const std::string& value, const std::set<std::string>& allowed, const std::string& record, Id id, const std::string& field) {
  if (allowed.count(value)) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  refuse(record, id, field, "'" + value.substr(0, 60) + "' is not one of " + list);
}

/// A stored JSON document: parsed with the API's limits (depth, memory), of the expected type.
Json document(const std::string& text, std::size_t max_bytes, bool array, const std::string& record, Id id, const std::string& field) {
  if (text.size() > max_bytes) refuse(record, id, field, "holds " + std::to_string(text.size()) + " bytes, more than " + std::to_string(max_bytes));
  try {
    if (array) {
      const JsonShape shape = scan_json_shape(text);
      if (shape.max_depth > 64) refuse(record, id, field, "is nested deeper than 64 levels");
      Json j = Json::parse(text);
      if (!j.is_array()) refuse(record, id, field, "must be a JSON array");
      return j;
    }
    return parse_object(text);
  } catch (const ApiError& e) {
    refuse(record, id, field, e.detail());
  } catch (const Json::exception& e) {
    refuse(record, id, field, std::string("is not JSON: ") + e.what());
  }
}

void sample_time(double T, const std::string& record, Id id) {
  if (!(T >= kMinSampleTimeS && T <= kMaxSampleTimeS)) {
    refuse(record, id, "sample_time_s", "must lie between 1e-07 s and 10 s, not " + std::to_string(T));
  }
}

void same_sample_time(double T, double axis_T, const std::string& record, Id id) {
  if (!(std::abs(T - axis_T) <= 1e-12 * axis_T)) {
    refuse(record, id, "sample_time_s", std::to_string(T) + " s differs from the axis's " + std::to_string(axis_T) + " s");
  }
}

void length(std::int64_t n, const InputLimits& limits, const std::string& record, Id id) {
  if (n < 1 || n > limits.max_samples) {
    refuse(record, id, "length", std::to_string(n) + " samples; the limit is 1 … " + std::to_string(limits.max_samples));
  }
}

void signal_shape(const storage::NamedSignal& s, std::int64_t rows, int max_channels, const std::string& record, Id id) {
  const std::string field = "signals." + s.name;
  if (s.signal.length() != rows) refuse(record, id, field, "has " + std::to_string(s.signal.length()) + " samples, not " + std::to_string(rows));
  if (s.signal.channels() < 1 || s.signal.channels() > max_channels) {
    refuse(record, id, field, "has " + std::to_string(s.signal.channels()) + " channels; at most " + std::to_string(max_channels));
  }
}

/// The closed params schema of `kind` (every object refuses fields it does not describe); empty
/// for a name that is no job kind.
std::optional<Json> closed_params_schema(const std::string& kind) {
  auto schemas = find_job_schemas(kind);
  if (!schemas) return std::nullopt;
  close_object_schemas(schemas->params);
  return std::move(schemas->params);
}

const std::set<std::string> kStages = {"sim", "lab"};
const std::vector<std::string> kIlcAlgorithmNames = names::ilc_algorithms().names();
const std::set<std::string> kIlcAlgorithms(kIlcAlgorithmNames.begin(), kIlcAlgorithmNames.end());
const std::set<std::string> kSessionStatuses = {"waiting_for_trial", "running", "converged", "diverged", "stopped"};
const std::set<std::string> kJobStatuses = {"queued", "running", "succeeded", "failed", "cancelled"};

}  // namespace

void validate_history_records(const storage::AxisHistory& h, const InputLimits& limits) {
  const storage::AxisRecord& axis = h.axis;
  // The axis: its definition builds as the API builds it, and the record agrees with the model.
  {
    const Json def = document(axis.definition_json, kMaxDocumentBytes, false, "axis", axis.id, "definition_json");
    std::optional<AxisModel> built;
    try {
      built.emplace(axis_model_from_definition(axis.name, def, limits));
    } catch (const ApiError& e) {
      refuse("axis", axis.id, "definition_json" + (e.field().empty() ? std::string() : "." + e.field()), e.detail());
    }
    const AxisModel& model = *built;
    if (axis.name.empty() || axis.name.size() > 200) refuse("axis", axis.id, "name", "must be 1 … 200 characters");
    sample_time(axis.sample_time_s, "axis", axis.id);
    same_sample_time(model.sample_time_s, axis.sample_time_s, "axis", axis.id);
    if (axis.preset != def.value("preset", std::string())) refuse("axis", axis.id, "preset", "'" + axis.preset + "' is not the definition's");
    if (axis.inputs != model.plant.inputs() || axis.outputs != model.plant.outputs()) {
      refuse("axis", axis.id, "inputs", "the record says " + std::to_string(axis.outputs) + " × " + std::to_string(axis.inputs) +
                                            ", the definition's plant is " + std::to_string(model.plant.outputs()) + " × " +
                                            std::to_string(model.plant.inputs()));
    }
    if (axis.structure != structure_name(model.structure)) refuse("axis", axis.id, "structure", "'" + axis.structure + "' is not the definition's");
  }
  for (const auto& r : h.references) {
    one_of(r.kind, {"fourth_order", "triangle", "star", "samples"}, "reference", r.id, "kind");
    if (r.name.empty() || r.name.size() > 200) refuse("reference", r.id, "name", "must be 1 … 200 characters");
    sample_time(r.sample_time_s, "reference", r.id);
    length(r.length, limits, "reference", r.id);
    if (r.channels < 1 || r.channels > limits.max_channels) refuse("reference", r.id, "channels", std::to_string(r.channels) + " channels");
    (void)document(r.params_json, kMaxDocumentBytes, false, "reference", r.id, "params_json");
    std::set<std::string> names;
    for (const auto& s : r.signals) {
      one_of(s.name, {"position", "velocity", "acceleration", "jerk", "snap"}, "reference", r.id, "signals." + s.name);
      signal_shape(s, r.length, r.channels, "reference", r.id);
      if (s.signal.channels() != r.channels) refuse("reference", r.id, "signals." + s.name, "has another channel count than the reference");
      names.insert(s.name);
    }
    if (names.size() != 5) refuse("reference", r.id, "signals", "must hold position, velocity, acceleration, jerk and snap");
  }
  const std::vector<std::string>& trial_names = trial_signal_names();
  const std::set<std::string> known_trial_signals(trial_names.begin(), trial_names.end());
  for (const auto& t : h.trials) {
    one_of(t.source, kStages, "trial", t.id, "source");
    same_sample_time(t.sample_time_s, axis.sample_time_s, "trial", t.id);
    length(t.length, limits, "trial", t.id);
    if (!t.applied_json.empty()) {
      const Json applied = document(t.applied_json, kMaxAppliedBytes, false, "trial", t.id, "applied_json");
      try {
        require_valid_applied(applied, "applied_json");
      } catch (const ApiError& e) {
        refuse("trial", t.id, "applied_json", e.detail());
      }
    }
    (void)document(t.metrics_json, kMaxDocumentBytes, false, "trial", t.id, "metrics_json");
    for (const auto& s : t.signals) {
      one_of(s.name, known_trial_signals, "trial", t.id, "signals." + s.name);
      signal_shape(s, t.length, std::max(axis.inputs, axis.outputs), "trial", t.id);
    }
  }
  for (const auto& ih : h.ilc_sessions) {
    const auto& s = ih.session;
    one_of(s.stage, kStages, "ILC session", s.id, "stage");
    one_of(s.algorithm, kIlcAlgorithms, "ILC session", s.id, "algorithm");
    one_of(s.status, kSessionStatuses, "ILC session", s.id, "status");
    (void)document(s.settings_json, kMaxDocumentBytes, false, "ILC session", s.id, "settings_json");
    if (s.iteration < 0 || s.iteration > 100000) refuse("ILC session", s.id, "iteration", std::to_string(s.iteration));
    for (const auto& sig : ih.signals) {
      if (sig.signal.length() < 1 || sig.signal.length() > limits.max_samples) refuse("ILC session", s.id, "signals", "a signal of " + std::to_string(sig.signal.length()) + " samples");
    }
  }
  for (const auto& jh : h.jobs) {
    const auto& j = jh.job;
    const std::optional<Json> params_schema = closed_params_schema(j.kind);
    if (!params_schema) refuse("job", j.id, "kind", "'" + j.kind.substr(0, 60) + "' is not a job kind of this fftune");
    one_of(j.status, kJobStatuses, "job", j.id, "status");
    if (!(j.progress >= 0.0 && j.progress <= 1.0)) refuse("job", j.id, "progress", "must lie in [0, 1]");
    const Json params = document(j.params_json, kMaxDocumentBytes, false, "job", j.id, "params_json");
    if (const auto unknown = first_unknown_field(params, *params_schema, "params", /*stored=*/true)) {
      refuse("job", j.id, unknown->path, "is not a field of a " + j.kind + " job");
    }
    if (!j.result_json.empty()) (void)document(j.result_json, kMaxDocumentBytes, false, "job", j.id, "result_json");
    if (j.message.size() > 100000 || j.error.size() > 100000) refuse("job", j.id, "message", "longer than 100 000 characters");
  }
  for (const auto& ch : h.controllers) {
    const auto& c = ch.controller;
    same_sample_time(c.sample_time_s, axis.sample_time_s, "controller", c.id);
    (void)document(c.definition_json, kMaxDocumentBytes, false, "controller", c.id, "definition_json");
    (void)document(c.provenance_json, kMaxDocumentBytes, false, "controller", c.id, "provenance_json");
    std::optional<Signal> u_ff;
    for (const auto& s : ch.signals) {
      if (s.name == "u_ff") u_ff = s.signal;
    }
    try {
      (void)controller_from_record(c, u_ff);
    } catch (const ApiError& e) {
      refuse("controller", c.id, "definition_json", e.detail());
    }
    if (c.fit_error && !(*c.fit_error >= 0.0)) refuse("controller", c.id, "fit_error", "must be >= 0");
    for (const auto& e : ch.evaluations) {
      if (!(e.rms >= 0.0) || !(e.max_abs >= 0.0)) refuse("controller evaluation", e.id, "rms", "must be >= 0");
    }
  }
  for (const auto& th : h.tuning_sessions) {
    const auto& s = th.session;
    one_of(s.method, {"iv", "basis", "mdi"}, "tuning session", s.id, "method");
    one_of(s.stage, kStages, "tuning session", s.id, "stage");
    one_of(s.status, kSessionStatuses, "tuning session", s.id, "status");
    (void)document(s.settings_json, kMaxDocumentBytes, false, "tuning session", s.id, "settings_json");
    const Json theta = document(s.theta_json, kMaxDocumentBytes, true, "tuning session", s.id, "theta_json");
    for (const Json& x : theta) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) refuse("tuning session", s.id, "theta_json", "holds a value that is not a finite number");
    }
    for (const auto& t : th.tasks) {
      (void)document(t.theta_json, kMaxDocumentBytes, true, "tuning session", s.id, "tasks.theta_json");
      (void)document(t.metrics_json, kMaxDocumentBytes, false, "tuning session", s.id, "tasks.metrics_json");
    }
  }
}

}  // namespace fftune::server
