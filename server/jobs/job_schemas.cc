#include "server/jobs/job_schemas.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/jobs/job_schemas_internal.h"

namespace fftune::server {
namespace {

// The shared schemas, by name. Those that are API types of their own are published in the
// OpenAPI document's components under these names (shared_job_schemas()).
constexpr std::string_view kShared = R"json({
  "Id": {"type": "integer", "minimum": 1, "maximum": 4611686018427387904, "description": "a record's id"},
  "Timestamp": {"type": "string", "minLength": 24, "maxLength": 24,
                "description": "UTC, ISO 8601 with milliseconds: 2025-01-31T12:00:00.000Z"},
  "Real": {"type": ["number", "null"], "description": "null where the value is not finite (a run that blew up)"},
  "Signal": {
    "description": "samples at the axis's sample time: [x0, x1, …] for one channel, [[ch0…], [ch1…], …] per channel (finite numbers; at most fftuned serve --max-samples per channel)",
    "anyOf": [{"type": "array", "items": {"type": "number"}},
              {"type": "array", "items": {"type": "array", "items": {"type": "number"}}}]
  },
  "PerChannel": {"type": ["number", "array", "null"], "items": {"type": ["number", "null"]},
                 "description": "a number for one channel, an array with one value per channel otherwise; null where not finite"},
  "PerAxis": {"type": "array", "items": {"type": ["number", "null"]},
              "description": "one value per axis (output channel), null where not finite"},
  "Range": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2,
            "description": "[min, max], integers, both included; min ≤ max"},
  "Schedule": {
    "type": "array", "minItems": 1, "maxItems": 100,
    "description": "the tasks in order: each reference (of the axis, at its sample time) run for its number of iterations",
    "items": {
      "type": "object", "required": ["reference_id"],
      "properties": {
        "reference_id": {"@": "Id", "description": "a reference of the axis"},
        "iterations": {"type": "integer", "minimum": 1, "maximum": 1000, "description": "tasks (trials) on this reference"}
      }
    }
  },
  "BasisTerms": {
    "type": "array", "minItems": 1, "uniqueItems": true,
    "items": {"enum": ["position", "velocity", "acceleration", "jerk", "snap"]},
    "description": "basis terms: the planned derivatives of the reference that make the columns of the regressor, in this order"
  },
  "IlcIterationMetrics": {
    "type": "object", "required": ["iteration", "rms", "max", "feedforward_max"], "additionalProperties": false,
    "properties": {
      "iteration": {"type": "integer", "minimum": 0, "description": "0 = the first trial"},
      "rms": {"@": "PerChannel", "description": "RMS of the tracking error e (output unit)"},
      "max": {"@": "PerChannel", "description": "max |e| (output unit)"},
      "feedforward_max": {"@": "Real", "description": "max |u_ff| of the feedforward applied in that trial (input unit)"}
    }
  },
  "IlcRunHistoryRow": {
    "type": "object", "required": ["iteration", "rms", "max"], "additionalProperties": false,
    "properties": {
      "iteration": {"type": "integer", "minimum": 0, "description": "0 = the first trial"},
      "rms": {"@": "PerAxis", "description": "RMS of the tracking error per axis (output unit)"},
      "max": {"@": "PerAxis", "description": "max |e| per axis (output unit)"}
    }
  },
  "AlphaSegment": {
    "type": "object", "required": ["time_s", "start_s", "end_s", "frequency_hz", "axis"], "additionalProperties": false,
    "description": "a time segment whose error holds energy above Ω*_LTI (seed 002 sec. V-B; rule in docs/algorithms.md)",
    "properties": {
      "time_s": {"type": "number", "description": "where the high-band energy peaks (s)"},
      "start_s": {"type": "number", "description": "start of the segment (s)"},
      "end_s": {"type": "number", "description": "end of the segment (s)"},
      "frequency_hz": {"type": "number", "description": "the highest frequency that holds energy in the segment (Hz)"},
      "axis": {"type": "array", "items": {"type": "integer", "minimum": 0}, "description": "the channels (axes) it was found in"}
    }
  },
  "QGaussianLtv": {
    "type": "object", "required": ["type", "beta_hz"],
    "description": "a time-varying Gaussian Q (seed 002 sec. V): bandwidth Ω_β, raised to Ω_α in segments, smoothed",
    "properties": {
      "type": {"const": "gaussian_ltv"},
      "beta_hz": {"type": "number", "exclusiveMinimum": 0, "description": "Ω_β: the bandwidth outside the segments (Hz)"},
      "segments": {
        "type": "array",
        "items": {
          "type": "object", "required": ["time_s", "bandwidth_hz", "width_samples"],
          "properties": {
            "time_s": {"type": "number", "description": "centre of the segment (s)"},
            "bandwidth_hz": {"type": "number", "exclusiveMinimum": 0, "description": "Ω_α: the bandwidth in the segment (Hz)"},
            "width_samples": {"type": "integer", "minimum": 1, "maximum": 100000, "description": "N_α: its half width (samples)"}
          }
        }
      },
      "smoothing_samples": {"type": "integer", "minimum": 0, "maximum": 100000, "default": 5,
                            "description": "moving-average smoothing of the profile Ω(k) (samples)"},
      "support": {"type": "integer", "minimum": 1, "maximum": 100000, "default": 50, "description": "Gaussian support N_Q (samples)"}
    }
  },
  "DeltaFCandidate": {
    "type": "object", "required": ["d", "m", "n", "fit_error", "equation_error", "stable", "stabilized"], "additionalProperties": false,
    "description": "one candidate ΔF(z) = z^d B(z)/A(z) of seed 000 sec. V-B",
    "properties": {
      "d": {"type": "integer", "description": "shift d (samples)"},
      "m": {"type": "integer", "minimum": 0, "description": "order of B"},
      "n": {"type": "integer", "minimum": 0, "description": "order of A"},
      "fit_error": {"@": "Real", "description": "RMS of the output error of the filter as it runs, against the target (target unit); null when the candidate is not ranked (unstable and excluded, or rank deficient)"},
      "equation_error": {"@": "Real", "description": "RMS of the least-squares equation error (target unit)"},
      "stable": {"type": "boolean", "description": "A(z) has all roots within the radius 1 - pole_margin (strictly inside the unit circle for a margin of 0)"},
      "stabilized": {"type": "boolean", "description": "fit_error is that of the filter with its unstable poles reflected (unstable = reflect)"}
    }
  },
  "DeltaFSearch": {
    "type": "object", "additionalProperties": false,
    "required": ["best", "per_d", "min_equation_error_per_d", "candidates_evaluated", "stable_count", "unstable_count",
                 "rank_deficient_count", "target_rms", "selection_rule"],
    "description": "the exhaustive (d, m, n) search of seed 000 sec. V-B, VII",
    "properties": {
      "best": {
        "@": "DeltaFCandidate", "type": ["object", "null"],
        "required": ["d", "m", "n", "fit_error", "equation_error", "stable", "stabilized", "b", "a"],
        "description": "the selected candidate with its coefficients; null when no candidate is ranked",
        "properties": {
          "b": {"type": "array", "items": {"type": "number"}, "description": "B(z) coefficients, descending powers of z"},
          "a": {"type": "array", "items": {"type": "number"}, "description": "A(z) coefficients, descending powers of z (a0 = 1)"}
        }
      },
      "per_d": {"type": "array", "items": {"@": "DeltaFCandidate"},
                "description": "the best ranked candidate for each d, ordered by d (fit_error null where none is ranked): seed 000 Fig. 8a"},
      "min_equation_error_per_d": {"type": "array", "items": {"@": "DeltaFCandidate"},
                                   "description": "the smallest equation error per d regardless of stability (what least squares alone would pick)"},
      "candidates_evaluated": {"type": "integer", "minimum": 0},
      "stable_count": {"type": "integer", "minimum": 0},
      "unstable_count": {"type": "integer", "minimum": 0},
      "rank_deficient_count": {"type": "integer", "minimum": 0},
      "target_rms": {"type": "number", "description": "RMS of the target signal (target unit)"},
      "selection_rule": {"type": "string", "description": "how best was chosen, in words"}
    }
  },
  "BasisFit": {
    "type": "object", "additionalProperties": false,
    "required": ["coefficients", "standard_errors", "units", "alignment", "residual_rms", "target_rms", "condition_number",
                 "raw_condition_number"],
    "description": "least squares of a signal on the planned derivatives (seed 000 eq. 13–15, by QR)",
    "properties": {
      "coefficients": {"type": "object", "additionalProperties": {"type": "number"},
                       "description": "per basis term, SI units (input unit · s^order / output unit, as in units)"},
      "standard_errors": {"type": "object", "additionalProperties": {"@": "Real"}, "description": "per basis term, in the coefficient's unit"},
      "units": {"type": "object", "additionalProperties": {"type": "string"}, "description": "per basis term, e.g. \"N s²/m\""},
      "alignment": {"enum": ["planned", "backward_difference"]},
      "residual_rms": {"type": "number", "description": "RMS of the fit residual (input unit)"},
      "target_rms": {"type": "number", "description": "RMS of the fitted signal (input unit)"},
      "condition_number": {"@": "Real", "description": "2-norm condition number of the regressor with unit-norm columns"},
      "raw_condition_number": {"@": "Real", "description": "2-norm condition number of the regressor as built"}
    }
  },
  "TuningHistoryRow": {
    "type": "object", "required": ["iteration", "reference_id", "rms", "max", "theta", "condition_number"], "additionalProperties": false,
    "properties": {
      "iteration": {"type": "integer", "minimum": 0, "description": "task index, 0 = the first (θ = 0: feedback only)"},
      "reference_id": {"@": "Id", "description": "the reference the task ran"},
      "rms": {"@": "Real", "description": "RMS of the task's error (output unit)"},
      "max": {"@": "Real", "description": "max |e| of the task (output unit)"},
      "theta": {"type": "array", "items": {"type": "number"}, "description": "θ the task ran with"},
      "condition_number": {"@": "Real", "description": "of the update computed from this task"}
    }
  },
  "TuningParameters": {
    "type": "object", "additionalProperties": false,
    "description": "iterative feedforward tuning task by task; unknown fields are a 400",
    "properties": {
      "method": {"enum": ["iv", "basis", "mdi"], "default": "iv",
                 "description": "iv: seed 001 basis (velocity … snap) by instrumental variables; basis: polynomial basis (position … jerk); mdi: seed 003 model-data integrated ILC (C_mb from the nominal model, FIR θ)"},
      "stage": {"enum": ["sim", "lab"], "default": "sim", "description": "sim: the virtual stage runs the tasks (POST …/run); lab: the rig's trials are uploaded"},
      "estimator": {"enum": ["instrumental_variable", "least_squares"], "default": "instrumental_variable"},
      "terms": {"@": "BasisTerms", "description": "iv and basis: default [velocity, acceleration, jerk, snap] (iv), [position, velocity, acceleration, jerk] (basis)"},
      "bootstrap_iterations": {"type": "integer", "minimum": 1, "maximum": 100, "default": 10, "description": "iv and basis: M of seed 001 Procedure 1"},
      "taps": {"type": "integer", "minimum": 1, "maximum": 64, "default": 4, "description": "mdi: FIR taps n"},
      "we": {"type": "number", "exclusiveMinimum": 0, "default": 1, "description": "mdi: error weight"},
      "wu": {"type": "number", "minimum": 0, "default": 0, "description": "mdi: input weight"},
      "wdu": {"type": "number", "minimum": 0, "default": 0, "description": "mdi: input-change weight"},
      "u_limit": {"type": ["number", "null"], "exclusiveMinimum": 0,
                  "description": "the largest |u_ff| the stage may be given (input unit); required on the lab stage; null: unlimited"},
      "max_tasks": {"type": "integer", "minimum": 1, "maximum": 10000, "default": 50, "description": "the session stops after this many tasks"},
      "divergence_growth": {"type": "number", "exclusiveMinimum": 1, "default": 3,
                            "description": "a task whose RMS error exceeds this × the best earlier task on its reference marks the session diverged"}
    }
  },
  "TuningSession": {
    "type": "object", "additionalProperties": false,
    "required": ["id", "axis_id", "method", "stage", "parameters", "status", "status_reason", "iteration", "theta", "history",
                 "created_at", "created_by", "updated_at"],
    "properties": {
      "id": {"@": "Id"},
      "axis_id": {"@": "Id"},
      "method": {"enum": ["iv", "basis", "mdi"]},
      "stage": {"enum": ["sim", "lab"]},
      "parameters": {"@": "TuningParameters", "description": "the parameters with every default filled in"},
      "status": {"enum": ["waiting_for_trial", "running", "diverged", "stopped"]},
      "status_reason": {"type": "string"},
      "iteration": {"type": "integer", "minimum": 0, "description": "tasks learned from so far"},
      "theta": {"type": "array", "items": {"type": "number"},
                "description": "the current θ: basis coefficients (SI units, in the order of terms) or the MDI FIR taps"},
      "history": {"type": "array",
                  "items": {"@": "TuningHistoryRow", "required": ["iteration", "reference_id", "trial_id", "rms", "max", "theta", "condition_number"],
                            "properties": {"trial_id": {"@": "Id", "description": "the stored trial of the task"}}}},
      "created_at": {"@": "Timestamp"},
      "created_by": {"type": "string"},
      "updated_at": {"@": "Timestamp"},
      "trial_id": {"@": "Id", "description": "in the answer to an upload (POST /api/v1/tuning-sessions/{id}/trials): the stored trial of the task"},
      "warning": {"type": "string", "description": "in the answer to an upload accepted with accept_mismatch: how its applied u_ff differed from the one issued"}
    }
  }
})json";

// Shared schemas that are parts, not API types: used by the kinds only.
constexpr std::string_view kPartsOnly[] = {"Real", "Range", "IlcRunHistoryRow", "TuningHistoryRow"};

const Json& shared_text() {
  static const Json shared = Json::parse(kShared);
  return shared;
}

Json expand(const Json& j, int depth) {
  if (depth > 32) throw std::logic_error("job schemas: \"@\" references nest too deep");
  if (j.is_array()) {
    Json out = Json::array();
    for (const Json& e : j) out.push_back(expand(e, depth + 1));
    return out;
  }
  if (!j.is_object()) return j;
  Json out = Json::object();
  for (const auto& [key, value] : j.items()) {
    if (key != "@") out[key] = expand(value, depth + 1);
  }
  if (const auto it = j.find("@"); it != j.end()) {
    Json base = expand(shared_text().at(it->get<std::string>()), depth + 1);
    base.merge_patch(out);
    return base;
  }
  return out;
}

}  // namespace

namespace job_schemas_internal {

Json schema(std::string_view text) { return expand(Json::parse(text), 0); }

}  // namespace job_schemas_internal

const std::map<std::string, Json>& shared_job_schemas() {
  static const std::map<std::string, Json> published = [] {
    std::map<std::string, Json> out;
    for (const auto& [name, value] : shared_text().items()) {
      bool part = false;
      for (std::string_view p : kPartsOnly) part = part || p == name;
      if (!part) out.emplace(name, expand(value, 0));
    }
    return out;
  }();
  return published;
}

void close_object_schemas(Json& schema) {
  if (schema.is_array()) {
    for (Json& item : schema) close_object_schemas(item);
    return;
  }
  if (!schema.is_object()) return;
  if (schema.contains("properties") && schema["properties"].is_object() && !schema.contains("additionalProperties")) {
    schema["additionalProperties"] = false;
  }
  for (auto& [key, sub] : schema.items()) {
    if (key == "properties") {
      for (auto& [name, property] : sub.items()) close_object_schemas(property);
    } else if (key == "items" || key == "additionalProperties" || key == "anyOf" || key == "oneOf" || key == "allOf") {
      close_object_schemas(sub);
    }
  }
}

namespace {

/// The properties `schema` lists, with those of its anyOf/oneOf/allOf branches.
void listed_properties(const Json& schema, std::vector<std::pair<std::string, const Json*>>& out) {
  if (!schema.is_object()) return;
  if (const auto it = schema.find("properties"); it != schema.end() && it->is_object()) {
    for (const auto& [name, property] : it->items()) out.emplace_back(name, &property);
  }
  for (const char* branches : {"anyOf", "oneOf", "allOf"}) {
    if (const auto it = schema.find(branches); it != schema.end() && it->is_array()) {
      for (const Json& branch : *it) listed_properties(branch, out);
    }
  }
}

bool closed(const Json& schema) {
  if (!schema.is_object()) return false;
  const auto it = schema.find("additionalProperties");
  return it != schema.end() && it->is_boolean() && !it->get<bool>();
}

}  // namespace

std::optional<UnknownField> first_unknown_field(const Json& value, const Json& schema, const std::string& path, bool stored) {
  if (!schema.is_object()) return std::nullopt;
  // A value that fits one branch of an anyOf/oneOf of alternative shapes (Signal: an array or an
  // array of arrays) is checked against that branch.
  for (const char* branches : {"anyOf", "oneOf"}) {
    const auto it = schema.find(branches);
    if (it == schema.end() || !it->is_array() || schema.contains("properties")) continue;
    std::optional<UnknownField> first;
    for (const Json& branch : *it) {
      auto found = first_unknown_field(value, branch, path, stored);
      if (!found) return std::nullopt;
      if (!first) first = std::move(found);
    }
    return first;
  }
  if (value.is_object()) {
    std::vector<std::pair<std::string, const Json*>> properties;
    listed_properties(schema, properties);
    const auto additional = schema.find("additionalProperties");
    for (const auto& [key, member] : value.items()) {
      const auto listed = std::find_if(properties.begin(), properties.end(), [&](const auto& p) { return p.first == key; });
      if (listed != properties.end()) {
        if (!stored && listed->second->value("readOnly", false)) return UnknownField{join_path(path, key), "", true};
        if (auto found = first_unknown_field(member, *listed->second, join_path(path, key), stored)) return found;
      } else if (closed(schema)) {
        std::string known;
        for (const auto& [name, _] : properties) {
          if (known.find(name) == std::string::npos) known += (known.empty() ? "" : ", ") + name;
        }
        return UnknownField{join_path(path, key), known};
      } else if (additional != schema.end() && additional->is_object()) {
        if (auto found = first_unknown_field(member, *additional, join_path(path, key), stored)) return found;
      }
    }
    return std::nullopt;
  }
  if (value.is_array()) {
    const auto items = schema.find("items");
    if (items == schema.end()) return std::nullopt;
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (auto found = first_unknown_field(value[i], *items, path + "[" + std::to_string(i) + "]", stored)) return found;
    }
  }
  return std::nullopt;
}

std::optional<JobSchemas> find_job_schemas(std::string_view kind) {
  for (const auto* table : {&job_schemas_internal::ff_schema_table(), &job_schemas_internal::ilc_schema_table()})
    for (const auto& [name, build] : *table)
      if (name == kind) return build();
  return std::nullopt;
}

JobSchemas job_schemas(std::string_view kind) {
  auto s = find_job_schemas(kind);
  if (!s) throw std::out_of_range("no schemas for job kind " + std::string(kind));
  return *std::move(s);
}

}  // namespace fftune::server
