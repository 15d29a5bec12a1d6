#pragma once
/// @file
/// ILC session parameters in JSON (DESIGN.md "ILC session parameters") ↔ core IlcSettings:
///   {"reference_id", "stage": "sim"|"lab", "algorithm": "tc_inversion"|"model_inversion"|"noilc",
///    "gamma", "q": {"type":"none"} | {"type":"gaussian","bandwidth_hz","support"} |
///          {"type":"butterworth","bandwidth_hz","order","support"} |
///          {"type":"gaussian_ltv","beta_hz","segments":[{"time_s","bandwidth_hz","width_samples"}],
///           "smoothing_samples","support"},
///    "max_iterations", "u_limit", "divergence_growth", "convergence_tolerance",
///    "tc_inverse": "nmpzitc"|"zpetc", "we", "wu", "wdu"}
/// Defaults: algorithm tc_inversion on SISO parallel axes, model_inversion otherwise; gamma 1;
/// q none; max_iterations 10; u_limit required on the lab stage (unlimited on the virtual stage).

#include "core/ilc/learner.h"
#include "server/json/json_util.h"
#include "storage/records.h"

namespace fftune::server {

/// Parses and validates session parameters for an axis and reference; returns the normalized
/// parameters (every default filled in) to store. @throws ApiError 400 naming the field.
Json normalize_ilc_parameters(const Json& body, const AxisModel& axis, Eigen::Index reference_length);

/// The core settings of normalized parameters (q built for the reference length).
IlcSettings ilc_settings_from_json(const Json& parameters, double sample_time_s, Eigen::Index reference_length);

IlcStatus ilc_status_from_string(const std::string& s);

/// {"rms","max","feedforward_max"} of an iteration (numbers for one channel, arrays otherwise).
Json ilc_iteration_metrics(const IlcIteration& it);
/// The core iteration from a stored one.
IlcIteration ilc_iteration_from_record(const storage::IlcIterationRecord& r);

/// {"id","axis_id","reference_id","stage","algorithm","parameters","status","status_reason",
///  "iteration","history":[{"iteration","trial_id","rms","max","feedforward_max"}],"plots",…}
Json ilc_session_to_json(const storage::IlcSessionRecord& s, const std::vector<storage::IlcIterationRecord>& iterations);

}  // namespace fftune::server
