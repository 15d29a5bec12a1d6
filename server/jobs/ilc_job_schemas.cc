// The params and result schemas of the ILC job kinds: the params' scalar fields generated from
// their typed params (ilc_params.h), the rest read from their validate and run code in
// ilc_jobs.cc (job_schemas.h says which subset of JSON Schema and why params stay open).

#include "server/jobs/job_schemas.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_schemas_internal.h"

namespace fftune::server {
namespace {

using job_schemas_internal::schema;

constexpr std::string_view kIlcStatus = R"json({"enum": ["waiting_for_trial", "converged", "diverged", "stopped"]})json";

JobSchemas ilc_run() {
  Json result = schema(R"json({
    "type": "object", "required": ["session_id", "status", "iteration", "history"], "additionalProperties": false,
    "x-signals": [],
    "properties": {
      "session_id": {"@": "Id"},
      "status": {"description": "the session's status after the run"},
      "iteration": {"type": "integer", "minimum": 0, "description": "iterations learned so far"},
      "history": {"type": "array", "items": {"@": "IlcRunHistoryRow"}, "description": "the session's whole history"}
    }
  })json");
  result["properties"]["status"].update(schema(kIlcStatus));
  return {schema(R"json({
    "type": "object", "required": ["session_id", "iterations"],
    "properties": {
      "session_id": {"@": "Id", "description": "an ILC session on the virtual stage (stage sim) that is waiting_for_trial (409 otherwise)"},
      "iterations": {"type": "integer", "minimum": 1, "maximum": 1000, "description": "learning iterations to run"},
      "until_iteration": {"type": "integer", "minimum": 1, "readOnly": true,
                          "description": "set by fftuned: the session's iteration when the run was submitted plus iterations (where it stops, also after a restart)"}
    }
  })json"),
          result};
}

JobSchemas q_bandwidth_search() {
  Json params = schema(R"json({
    "type": "object", "required": ["axis_id", "reference_id"],
    "properties": {
      "axis_id": {"@": "Id"},
      "reference_id": {"@": "Id", "description": "a reference of the axis"}
    }
  })json", ilc_params::bandwidth_search());
  Json result = schema(R"json({
    "type": "object", "required": ["max_convergent_hz", "eq5_first_failure_hz", "excitation", "steps", "plots"], "additionalProperties": false,
    "x-signals": [{"name": "best_error", "description": "the error of the last iteration at max_convergent_hz (absent when even the first step diverged)"}],
    "properties": {
      "max_convergent_hz": {"type": "number", "minimum": 0, "description": "Ω*_LTI: the highest bandwidth that converged (Hz); 0 if even the first diverged"},
      "eq5_first_failure_hz": {"@": "Real", "description": "eq. 5's bound from the axis's models: the lowest frequency where σ̄(I − γ P̂⁻¹ P) ≥ 1, P the simulator plant's process (null: none below Nyquist)"},
      "excitation": {"enum": ["reference", "step"]},
      "steps": {"type": "array", "description": "seed 002 Fig. 10: one per bandwidth tried",
                "items": {"type": "object", "required": ["bandwidth_hz", "converged", "status", "reason", "history", "eq5_max_product"], "additionalProperties": false,
                          "properties": {"bandwidth_hz": {"type": "number"},
                                         "converged": {"type": "boolean", "description": "learned without diverging (convergence_tolerance 0), or settled and stayed (> 0)"},
                                         "eq5_max_product": {"@": "Real", "description": "eq. 5 with this Q from the models: max |Q| σ̄(I − γ P̂⁻¹ P); < 1 predicts convergence"},
                                         "status": {"description": "the learner's final status"},
                                         "reason": {"type": "string"},
                                         "history": {"type": "array", "items": {"@": "IlcIterationMetrics"}}}}},
      "plots": {"type": "array", "items": {"enum": ["bandwidth_search"]}}
    }
  })json");
  result["properties"]["steps"]["items"]["properties"]["status"].update(schema(kIlcStatus));
  return {params, result};
}

JobSchemas wvtf() {
  Json params = schema(R"json({
    "type": "object", "required": ["trial_id", "lti_bandwidth_hz"],
    "properties": {
      "trial_id": {"@": "Id", "description": "a trial with an error signal e"},
      "lti_bandwidth_hz": {"type": "number", "exclusiveMinimum": 0, "examples": [100],
                           "description": "Ω*_LTI (Hz), below the Nyquist frequency: energy above it is sought"}
    }
  })json", ilc_params::wvtf());
  return {params, schema(R"json({
    "type": "object", "required": ["alpha_segments", "window", "rule", "plots", "frequency_bins"], "additionalProperties": false,
    "x-signals": [{"name": "error", "description": "the trial's error"},
                  {"name": "wvtf_{channel}", "description": "the Wigner–Ville distribution of channel {channel}: rows time (block maxima of |W|, sign kept, at most 1500), columns frequency"}],
    "properties": {
      "alpha_segments": {"type": "array", "items": {"@": "AlphaSegment"}},
      "window": {"type": "integer", "minimum": 1},
      "rule": {"type": "string", "description": "where the detection rule is stated"},
      "plots": {"type": "array", "items": {"enum": ["wvtf"]}},
      "frequency_bins": {"type": "integer", "minimum": 1, "description": "columns of the wvtf_{channel} signals"}
    }
  })json")};
}

JobSchemas ltv_q_tuning() {
  Json params = schema(R"json({
    "type": "object", "required": ["axis_id", "reference_id"],
    "properties": {
      "axis_id": {"@": "Id"},
      "reference_id": {"@": "Id", "description": "a reference of the axis"}
    }
  })json", ilc_params::ltv_q_tuning());
  params["properties"]["iterations"]["description"] = "learning iterations per candidate";
  return {params, schema(R"json({
    "type": "object", "additionalProperties": false,
    "required": ["lti_bandwidth_hz", "alpha_segments", "profile", "feedback_max", "lti_max", "ltv_max", "candidates", "plots"],
    "x-signals": [{"name": "feedback_error", "description": "the error without feedforward"},
                  {"name": "lti_error", "description": "the converged error with the LTI Q at Ω*_LTI (ILC1)"},
                  {"name": "ltv_error", "description": "the converged error with the tuned LTV Q (ILC2)"},
                  {"name": "profile_hz", "description": "the bandwidth profile Ω(k) (Hz)"},
                  {"name": "ltv_feedforward", "description": "the learned feedforward with the LTV Q"},
                  {"name": "reference", "description": "the reference's position"},
                  {"name": "wvtf_{channel}", "description": "the Wigner–Ville distribution of the LTI error, channel {channel}"}],
    "properties": {
      "lti_bandwidth_hz": {"type": "number", "description": "Ω*_LTI (Hz), given or found"},
      "alpha_segments": {"type": "array", "items": {"@": "AlphaSegment"}},
      "profile": {"@": "QGaussianLtv", "required": ["type", "beta_hz", "segments", "smoothing_samples", "support"],
                  "description": "the tuned profile, usable as an ILC session's q"},
      "feedback_max": {"@": "PerAxis", "description": "max |e| without feedforward, per axis (output unit)"},
      "lti_max": {"@": "PerAxis", "description": "converged max |e| with the LTI Q, per axis"},
      "ltv_max": {"@": "PerAxis", "description": "converged max |e| with the LTV Q, per axis"},
      "candidates": {"type": "array", "description": "every profile tried, in order",
                     "items": {"type": "object", "required": ["beta_hz", "alpha_hz", "width_samples", "converged", "max_error"], "additionalProperties": false,
                               "properties": {"beta_hz": {"type": "number"}, "alpha_hz": {"type": "number"}, "width_samples": {"type": "integer"},
                                              "converged": {"type": "boolean"},
                                              "max_error": {"@": "Real", "description": "max over axes of the last iteration's max |e|"}}}},
      "search": {"type": "object", "required": ["max_convergent_hz", "steps"], "additionalProperties": false,
                 "description": "the Q-bandwidth search (only when lti_bandwidth_hz was not given)",
                 "properties": {"max_convergent_hz": {"type": "number"},
                                "steps": {"type": "array",
                                          "items": {"type": "object", "required": ["bandwidth_hz", "converged", "history"], "additionalProperties": false,
                                                    "properties": {"bandwidth_hz": {"type": "number"}, "converged": {"type": "boolean"},
                                                                   "history": {"type": "array", "items": {"@": "IlcIterationMetrics"}}}}}}},
      "plots": {"type": "array", "items": {"enum": ["errors", "profile", "wvtf", "contour", "bandwidth_search"]},
                "description": "contour.png needs a two-axis reference"}
    }
  })json")};
}

JobSchemas noilc() {
  Json result = schema(R"json({
    "type": "object", "required": ["session_id", "history", "status", "weights", "max_u", "saturated_samples"], "additionalProperties": false,
    "x-signals": [],
    "properties": {
      "session_id": {"@": "Id", "description": "the ILC session the job created (algorithm noilc, stage sim)"},
      "history": {"type": "array", "items": {"@": "IlcRunHistoryRow"}},
      "status": {"description": "the session's status after the run"},
      "weights": {"type": "object", "additionalProperties": false, "required": ["we", "wu", "wdu", "chosen_within_range"],
                  "description": "the weights the session ran with",
                  "properties": {"we": {"type": "number"}, "wu": {"type": "number"}, "wdu": {"type": "number"},
                                 "chosen_within_range": {"type": "boolean", "description": "wu was not given and was chosen against the axis's input range"},
                                 "relative_wu": {"type": "number", "description": "wu / (we ‖SP‖²∞)"},
                                 "predicted_peak_fraction": {"type": "number", "description": "predicted max |u_ff| / the range (nominal model)"},
                                 "within": {"type": "boolean"}}},
      "max_u": {"type": "array", "items": {"@": "Real"}, "description": "per trial: the largest |u_fb + u_ff| commanded (input unit)"},
      "saturated_samples": {"type": "array", "items": {"type": "integer", "minimum": 0}, "description": "per trial: samples the amplifier clipped (all inputs)"}
    }
  })json");
  result["properties"]["status"].update(schema(kIlcStatus));
  Json params = schema(R"json({
    "type": "object", "required": ["axis_id", "reference_id"],
    "properties": {
      "axis_id": {"@": "Id"},
      "reference_id": {"@": "Id", "description": "a reference of the axis"}
    }
  })json", ilc_params::noilc());
  return {params, result};
}

}  // namespace

const job_schemas_internal::SchemaTable& job_schemas_internal::ilc_schema_table() {
  static const job_schemas_internal::SchemaTable t{
      {"ilc_run", ilc_run}, {"q_bandwidth_search", q_bandwidth_search}, {"wvtf", wvtf}, {"ltv_q_tuning", ltv_q_tuning}, {"noilc", noilc}};
  return t;
}

}  // namespace fftune::server
