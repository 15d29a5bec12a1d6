// The params and result schemas of the feedforward job kinds, read from their validate and run
// code in ff_jobs.cc (job_schemas.h says which subset of JSON Schema and why params stay open).

#include "server/jobs/job_schemas.h"
#include "server/jobs/ff_params.h"
#include "server/jobs/job_schemas_internal.h"

namespace fftune::server {
namespace {

using job_schemas_internal::schema;

JobSchemas pipeline() {
  return {schema(R"json({
    "type": "object", "required": ["axis_id", "reference_id"],
    "properties": {
      "axis_id": {"@": "Id", "description": "a SISO axis; its virtual stage runs every trial"},
      "reference_id": {"@": "Id", "description": "the training reference (of the axis)"},
      "evaluate_reference_ids": {"type": "array", "maxItems": 20, "items": {"@": "Id"}, "default": [],
                                 "description": "further references of the axis the controllers are evaluated on"},
      "terms": {"@": "BasisTerms", "default": ["acceleration", "jerk", "snap"]},
      "input_kind": {"enum": ["snap", "acceleration"], "default": "snap", "description": "the planned derivative ΔF(z) filters"},
      "d": {"@": "Range", "default": [0, 15], "description": "range of the ΔF shift d (samples); |d| < N/4"},
      "m": {"@": "Range", "default": [0, 20], "description": "range of the order of B (0 … 60); n + m + 1 < N"},
      "n": {"@": "Range", "default": [0, 20], "description": "range of the order of A (0 … 60)"},
      "unstable": {"enum": ["exclude", "reflect"], "default": "exclude",
                   "description": "unstable ΔF candidates: left out of the ranking, or ranked with their poles reflected into the unit circle"}
    }
  })json", ff_params::pipeline()),
          schema(R"json({
    "type": "object", "additionalProperties": false,
    "required": ["stages", "reference_ids", "basis", "coefficients", "deltaf", "deltaf_decision", "recommended", "recommendation_reason", "padding", "deltaf_selection",
                 "deltaf_first_flat", "deltaf_selected", "ilc_history", "residual_history", "controller_ids", "plots"],
    "x-signals": [
      {"name": "error_{stage}_{reference_index}", "description": "the tracking error of each stage on each reference (index into reference_ids)"},
      {"name": "ilc_signal", "description": "the converged ILC signal u_ILC (input unit)"},
      {"name": "basis_fit", "description": "the basis part of u_ILC as fitted"},
      {"name": "residual_signal", "description": "the residual ILC signal learned with the basis applied: the ΔF target"},
      {"name": "deltaf_output", "description": "ΔF's output on the training reference (when a candidate is ranked)"},
      {"name": "reference", "description": "the training reference's position"}
    ],
    "properties": {
      "stages": {"type": "array", "description": "one row per stage and reference evaluated",
                 "items": {"type": "object", "required": ["name", "reference_id", "rms", "max"], "additionalProperties": false,
                           "properties": {"name": {"enum": ["no_feedforward", "basis", "basis+ilc", "basis+training_ilc", "basis+deltaf", "basis+deltaf_d0"],
                                                   "description": "basis+training_ilc: the training reference's ILC signal applied as it is on another reference (seed 000 Fig. 9b e2); basis+deltaf_d0: the best ΔF with d = 0 (Fig. 9a e3)"},
                                          "reference_id": {"@": "Id"},
                                          "rms": {"@": "Real", "description": "RMS error (output unit)"},
                                          "max": {"@": "Real", "description": "max |e| (output unit)"}}}},
      "reference_ids": {"type": "array", "items": {"@": "Id"}, "description": "the training reference, then evaluate_reference_ids"},
      "basis": {"@": "BasisFit", "description": "the fit of u_ILC on the basis"},
      "coefficients": {"type": "object", "additionalProperties": {"type": "number"}, "description": "basis.coefficients again (SI units)"},
      "deltaf": {"@": "DeltaFSearch"},
      "deltaf_decision": {"type": "object", "additionalProperties": false,
                          "required": ["accepted", "reason", "pole_margin", "pole_radius", "dc_gain_relative_to_basis"],
                          "description": "whether ΔF joins the recommended controller: only if basis + ΔF has a lower RMS error than basis alone on the training reference and on every evaluation reference",
                          "properties": {"accepted": {"type": "boolean"},
                                         "reason": {"type": "string", "description": "why, naming the reference where ΔF was not better"},
                                         "pole_margin": {"type": "number", "description": "the margin the search used"},
                                         "pole_radius": {"@": "Real", "description": "max |pole| of the selected ΔF (null if none was found)"},
                                         "dc_gain_relative_to_basis": {"@": "Real", "description": "ΔF(1) over the basis coefficient of its input derivative (snap or acceleration); null without that term"}}},
      "recommended": {"enum": ["basis", "basis+deltaf", "none"], "description": "the recommended controller (its id in controller_ids): never one worse than basis alone, nor than no feedforward, on a reference evaluated; none when the basis is not better than no feedforward"},
      "recommendation_reason": {"type": "string", "description": "why, naming the reference that decided"},
      "padding": {"type": "object", "additionalProperties": false,
                  "required": ["lead_in_samples", "dwell_samples", "lead_in_needed", "dwell_needed", "reason"],
                  "description": "the rest added around the training reference when it starts or ends moving (the evaluation references get theirs likewise): every stage ran on the padded references, and error signals are that long",
                  "properties": {"lead_in_samples": {"type": "integer", "minimum": 0}, "dwell_samples": {"type": "integer", "minimum": 0},
                                 "lead_in_needed": {"type": "integer", "minimum": 0, "description": "T_c's relative degree + the preview of its non-minimum-phase zeros + ΔF's largest shift + 2"},
                                 "dwell_needed": {"type": "integer", "minimum": 0, "description": "T_c's relative degree + ten time constants of the headline crossover + the NMP preview"},
                                 "reason": {"type": "string", "description": "empty when nothing was added"}}},
      "deltaf_selection": {"enum": ["minimum", "first_flat"]},
      "deltaf_first_flat": {"type": ["object", "null"], "description": "seed 000's choice of d: {d, m, n, fit_error, …} as per_d's rows"},
      "deltaf_selected": {"type": ["object", "null"], "description": "the candidate the basis+deltaf controller uses"},
      "ilc_history": {"type": "array", "description": "the first learning phase (channel 0)",
                      "items": {"type": "object", "required": ["iteration", "rms", "max"], "additionalProperties": false,
                                "properties": {"iteration": {"type": "integer", "minimum": 0}, "rms": {"@": "Real"}, "max": {"@": "Real"}}}},
      "residual_history": {"type": "array", "description": "the second learning phase, with the basis applied (channel 0)",
                           "items": {"type": "object", "required": ["iteration", "rms", "max"], "additionalProperties": false,
                                     "properties": {"iteration": {"type": "integer", "minimum": 0}, "rms": {"@": "Real"}, "max": {"@": "Real"}}}},
      "controller_ids": {"type": "object", "required": ["basis"], "additionalProperties": false,
                         "description": "the stored controllers",
                         "properties": {"basis": {"@": "Id"}, "basis+deltaf": {"@": "Id", "description": "absent when no ΔF candidate is ranked or ΔF was rejected (deltaf_decision)"}}},
      "plots": {"type": "array", "items": {"enum": ["basis_fit", "deltaf_per_d", "deltaf_fit", "errors", "bode"]},
                "description": "GET /api/v1/jobs/{id}/plots/{name}.png (spectrum.png as well; errors and spectrum take ?reference= index)"}
    }
  })json")};
}

// ff_fit and deltaf_search read their target the same way (normalize_target in ff_jobs.cc).
constexpr std::string_view kTargetProperties = R"json({
  "ilc_session_id": {"@": "Id", "description": "the ILC session whose learned signal is the target (SISO axis)"},
  "iteration": {"type": "integer", "minimum": 0, "maximum": 100000, "description": "the session's iteration whose signal is fitted (default: its latest; not above it)"},
  "axis_id": {"@": "Id", "description": "or: a SISO axis …"},
  "reference_id": {"@": "Id", "description": "… a reference of it …"},
  "target": {"@": "Signal", "description": "… and the signal to fit: one channel, as many samples as the reference, not identically zero (input unit)"},
  "sample_time": {"type": "number", "exclusiveMinimum": 0, "description": "the target's sample time (s); with an axis it must equal the axis's"}
})json";

JobSchemas ff_fit() {
  Json params = schema(R"json({
    "type": "object",
    "anyOf": [{"required": ["ilc_session_id"]}, {"required": ["axis_id", "reference_id", "target"]}],
    "properties": {
      "terms": {"@": "BasisTerms", "default": ["acceleration", "jerk", "snap"]}
    }
  })json");
  params["properties"].update(schema(kTargetProperties));
  params["properties"]["input"] = {{"description", "not accepted (400): the regressor is built from reference_id's planned derivatives"}};
  Json result = schema(R"json({
    "@": "BasisFit",
    "required": ["coefficients", "standard_errors", "units", "alignment", "residual_rms", "target_rms", "condition_number",
                 "raw_condition_number", "controller_id", "plots"],
    "x-signals": [{"name": "ilc_signal", "description": "the fitted signal (input unit)"},
                  {"name": "basis_fit", "description": "the basis part of it as fitted"}],
    "properties": {
      "controller_id": {"@": "Id", "description": "the stored basis controller"},
      "plots": {"type": "array", "items": {"enum": ["basis_fit", "bode"]}}
    }
  })json");
  return {params, result};
}

JobSchemas deltaf_search() {
  Json params = schema(R"json({
    "type": "object",
    "anyOf": [{"required": ["ilc_session_id"]}, {"required": ["axis_id", "reference_id", "target"]},
              {"required": ["target", "input", "sample_time"]}],
    "properties": {
      "base_controller_id": {"@": "Id", "description": "a basis controller of the same axis: the result is basis + ΔF, stored as a controller"},
      "input": {"@": "Signal", "description": "explicit form, with target and sample_time and no axis: the input ΔF filters (one channel, as long as target); no controller is stored"},
      "input_kind": {"enum": ["snap", "acceleration"], "default": "snap", "description": "with an axis: the planned derivative of reference_id ΔF filters"},
      "d": {"@": "Range", "default": [0, 15], "description": "range of the shift d (samples); |d| < N/4"},
      "m": {"@": "Range", "default": [0, 20], "description": "range of the order of B (0 … 60); n + m + 1 < N"},
      "n": {"@": "Range", "default": [0, 20], "description": "range of the order of A (0 … 60)"},
      "unstable": {"enum": ["exclude", "reflect"], "default": "exclude",
                   "description": "unstable candidates: left out of the ranking, or ranked with their poles reflected into the unit circle"}
    }
  })json");
  params["properties"].update(schema(kTargetProperties));
  params["properties"]["ilc_session_id"]["description"] = "the ILC session whose (residual) learned signal is the target";
  Json result = schema(R"json({
    "@": "DeltaFSearch",
    "required": ["best", "per_d", "min_equation_error_per_d", "candidates_evaluated", "stable_count", "unstable_count",
                 "rank_deficient_count", "target_rms", "selection_rule", "plots"],
    "x-signals": [{"name": "target", "description": "the fitted signal"},
                  {"name": "deltaf_output", "description": "the best candidate's output (when one is ranked)"}],
    "properties": {
      "controller_id": {"@": "Id", "description": "the stored basis + ΔF controller (only with base_controller_id, when a candidate is ranked)"},
      "fitted": {"type": "string", "description": "with an axis: what the target was — the learned signal, or with base_controller_id the residual the base controller leaves (the session's own signal if it ran on top of that controller, else the signal minus the base's feedforward)"},
      "plots": {"type": "array", "items": {"enum": ["deltaf_per_d", "deltaf_fit", "bode"]}, "description": "bode only when a controller was stored"}
    }
  })json");
  return {params, result};
}

JobSchemas evaluate() {
  return {schema(R"json({
    "type": "object", "required": ["controller_id", "reference_ids"],
    "properties": {
      "controller_id": {"@": "Id", "description": "the controller to evaluate"},
      "reference_ids": {"type": "array", "minItems": 1, "maxItems": 50, "items": {"@": "Id"},
                        "description": "references of the controller's axis it can produce feedforward for"}
    }
  })json"),
          schema(R"json({
    "type": "object", "required": ["controller_id", "evaluations", "plots"], "additionalProperties": false,
    "x-signals": [{"name": "error_{index}", "description": "the tracking error on reference_ids[index]"}],
    "properties": {
      "controller_id": {"@": "Id"},
      "evaluations": {"type": "array", "description": "one per reference; the trials and the evaluations are stored",
                      "items": {"type": "object", "required": ["reference_id", "trial_id", "rms", "max"], "additionalProperties": false,
                                "properties": {"reference_id": {"@": "Id"}, "trial_id": {"@": "Id"},
                                               "rms": {"@": "Real", "description": "RMS error (output unit)"},
                                               "max": {"@": "Real", "description": "max |e| (output unit)"}}}},
      "plots": {"type": "array", "items": {"enum": ["errors", "bode"]}}
    }
  })json")};
}

// iv_tuning and mdi_ilc: one reference for `iterations` tasks, or a schedule.
constexpr std::string_view kTuningParams = R"json({
  "type": "object", "required": ["axis_id"],
  "anyOf": [{"required": ["reference_id"]}, {"required": ["schedule"]}],
  "properties": {
    "axis_id": {"@": "Id", "description": "a SISO axis with parallel feedforward"},
    "reference_id": {"@": "Id", "description": "one reference of the axis …"},
    "iterations": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 8, "description": "… for this many tasks"},
    "schedule": {"@": "Schedule", "description": "or varying references: [{reference_id, iterations (default 8)}] (replaces reference_id and iterations)"}
  }
})json";

constexpr std::string_view kTuningResult = R"json({
  "type": "object", "required": ["history", "theta", "controller_id", "final", "status", "reason", "plots"], "additionalProperties": false,
  "x-signals": [{"name": "final_error", "description": "the tuned controller's error on the schedule's last reference"}],
  "properties": {
    "history": {"type": "array", "items": {"@": "TuningHistoryRow"}},
    "theta": {"type": "array", "items": {"type": "number"}, "description": "the tuned θ"},
    "controller_id": {"@": "Id", "description": "the stored controller of the tuned θ"},
    "final": {"type": "object", "required": ["reference_id", "rms", "max"], "additionalProperties": false,
              "description": "the tuned controller evaluated once more on the last reference of the schedule (stored as an evaluation)",
              "properties": {"reference_id": {"@": "Id"}, "rms": {"@": "Real"}, "max": {"@": "Real"}}},
    "status": {"enum": ["completed", "stopped"],
               "description": "stopped: u_limit would have been exceeded (the θ stored is the last one that was safe). A run whose error grew past 3 × the best is not a result: the job fails, saying so, and stores no controller"},
    "reason": {"type": "string", "description": "empty when completed"},
    "plots": {"type": "array", "items": {"enum": ["iterations", "errors", "bode"]}}
  }
})json";

JobSchemas iv_tuning() {
  Json params = schema(kTuningParams);
  params["properties"].update(schema(R"json({
    "terms": {"@": "BasisTerms", "default": ["velocity", "acceleration", "jerk", "snap"],
              "description": "basis terms (add position for a plant with a static gain)"}
  })json"));
  params["properties"].update(ff_params::tuning(TuningMethod::kIvBasis).properties());
  Json result = schema(kTuningResult);
  result["properties"]["terms"] = schema(R"json({"@": "BasisTerms", "description": "the basis terms θ belongs to, in its order"})json");
  result["properties"]["updates"] = schema(R"json({
    "type": "array", "description": "the update computed from each task (one per history row)",
    "items": {"type": "object", "additionalProperties": false,
              "required": ["iteration", "standard_errors", "noise_std", "bootstrap_iterations", "bootstrap_converged", "bootstrap_change_se"],
              "properties": {
                "iteration": {"type": "integer", "minimum": 0},
                "standard_errors": {"type": "array", "items": {"@": "Real"},
                                    "description": "of θ^Δ per term (SI units), right under IV: the coloured residual of the loop (docs/algorithms.md); least squares: the white-residual formula"},
                "noise_std": {"@": "Real", "description": "σ of the white sensor noise the residual implies (output unit); null for least squares"},
                "bootstrap_iterations": {"type": "integer", "minimum": 1, "description": "solves done (≤ M)"},
                "bootstrap_converged": {"type": "boolean", "description": "the last solve changed θ^Δ by ≤ 1e-6 relative within M"},
                "bootstrap_change_se": {"@": "Real", "description": "the last solve's change in units of the standard errors"}}}
  })json");
  result["properties"]["warnings"] = schema(R"json({"type": "array", "items": {"type": "string"},
    "description": "e.g. a task whose instrument bootstrap stopped at M without converging"})json");
  result["required"].push_back("terms");
  result["required"].push_back("updates");
  result["required"].push_back("warnings");
  return {params, result};
}

JobSchemas mdi_ilc() {
  Json params = schema(kTuningParams);
  params["properties"].update(ff_params::tuning(TuningMethod::kMdi).properties());
  return {params, schema(kTuningResult)};
}

JobSchemas compare() {
  return {schema(R"json({
    "type": "object", "required": ["axis_id", "methods"],
    "anyOf": [{"required": ["schedule"]}, {"required": ["reference_id"]}],
    "properties": {
      "axis_id": {"@": "Id", "description": "a SISO axis with parallel feedforward"},
      "methods": {"type": "array", "minItems": 1, "uniqueItems": true,
                  "items": {"enum": ["zpetc", "zmetc", "nmpzitc", "noilc", "ilc", "basis", "iv", "mdi", "basis_ls", "mdi_ls"]},
                  "description": "zpetc, zmetc, nmpzitc: fixed model inverses; noilc (seed 003 Theorem 1) and ilc (seed 000 T_c⁻¹ u_fb) carry their learned signal across references (every reference then needs the same length); basis, iv, mdi: tuned by instrumental variables; basis_ls, mdi_ls: by least squares"},
      "schedule": {"@": "Schedule", "description": "[{reference_id, iterations (default 5)}]"},
      "reference_id": {"@": "Id", "description": "or one reference …"},
      "iterations": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 5, "description": "… for this many iterations"}
    }
  })json", ff_params::compare()),
          schema(R"json({
    "type": "object", "required": ["methods", "iterations", "controller_ids", "plots"], "additionalProperties": false,
    "x-signals": [{"name": "error_{method}", "description": "each method's error in the last iteration"}],
    "properties": {
      "methods": {"type": "array", "items": {"type": "string"}},
      "iterations": {"type": "array", "description": "seed 003 Tables 1–2: one row per iteration",
                     "items": {"type": "object", "required": ["iteration", "reference_id", "rms", "max"], "additionalProperties": false,
                               "properties": {"iteration": {"type": "integer", "minimum": 0}, "reference_id": {"@": "Id"},
                                              "rms": {"type": "object", "additionalProperties": {"@": "Real"}, "description": "per method: RMS error (output unit)"},
                                              "max": {"type": "object", "additionalProperties": {"@": "Real"}, "description": "per method: max |e| (output unit)"},
                                              "max_u": {"type": "object", "additionalProperties": {"@": "Real"}, "description": "per method: the largest |u_fb + u_ff| commanded (input unit)"},
                                              "saturated_samples": {"type": "object", "additionalProperties": {"type": "integer", "minimum": 0}, "description": "per method: samples the stage's amplifier clipped"}}}},
      "noilc_weights": {"type": "object", "additionalProperties": false, "required": ["we", "wu", "wdu", "chosen_within_range"],
                        "description": "with noilc: the weights it ran with",
                        "properties": {"we": {"type": "number"}, "wu": {"type": "number"}, "wdu": {"type": "number"},
                                       "chosen_within_range": {"type": "boolean", "description": "wu was chosen against the axis's input range"},
                                       "relative_wu": {"type": "number", "description": "wu / (we ‖SP‖²∞)"},
                                       "predicted_peak_fraction": {"type": "number", "description": "the predicted max |u_ff| / the range (nominal model)"},
                                       "within": {"type": "boolean", "description": "the prediction stayed within 80 % of the range"}}},
      "controller_ids": {"type": "object", "additionalProperties": {"@": "Id"},
                         "description": "per method, the stored final controller (every method but noilc and ilc)"},
      "plots": {"type": "array", "items": {"enum": ["iterations", "errors", "bode"]}}
    }
  })json")};
}

JobSchemas tuning_run() {
  return {schema(R"json({
    "type": "object", "required": ["session_id"],
    "anyOf": [{"required": ["reference_id"]}, {"required": ["schedule"]}],
    "properties": {
      "session_id": {"@": "Id", "description": "a tuning session on the virtual stage (stage sim) that is waiting_for_trial (409 otherwise)"},
      "reference_id": {"@": "Id", "description": "one reference of the session's axis …"},
      "iterations": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 5, "description": "… for this many tasks"},
      "schedule": {"@": "Schedule", "description": "or [{reference_id, iterations (default 5)}]"},
      "start_iteration": {"type": "integer", "minimum": 0, "readOnly": true,
                          "description": "set by fftuned: the session's iteration when the run was submitted (the run's tasks are counted from it)"}
    }
  })json"),
          schema(R"json({
    "@": "TuningSession",
    "description": "the session after the run (as GET /api/v1/tuning-sessions/{id}) with the run's outcome",
    "required": ["id", "axis_id", "method", "stage", "parameters", "status", "status_reason", "iteration", "theta", "history",
                 "created_at", "created_by", "updated_at", "outcome", "session_id", "plots"],
    "x-signals": [],
    "properties": {
      "outcome": {"type": "string", "description": "\"completed\", or why the run stopped (u_limit would be exceeded)"},
      "session_id": {"@": "Id"},
      "plots": {"type": "array", "items": {"enum": ["iterations"]}}
    }
  })json")};
}

}  // namespace

const job_schemas_internal::SchemaTable& job_schemas_internal::ff_schema_table() {
  static const job_schemas_internal::SchemaTable t{{"pipeline", pipeline}, {"ff_fit", ff_fit},       {"deltaf_search", deltaf_search},
                                                   {"evaluate", evaluate}, {"iv_tuning", iv_tuning}, {"mdi_ilc", mdi_ilc},
                                                   {"compare", compare},   {"tuning_run", tuning_run}};
  return t;
}

}  // namespace fftune::server
