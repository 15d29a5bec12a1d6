#pragma once
/// @file
/// Feedforward controllers in JSON ↔ core FeedforwardController — the one mapping of the type.
/// The definition (stored as the controller's definition_json, answered as "definition"):
///   {"kind", "sample_time",
///    "basis": {"alignment": "planned"|"backward_difference", "terms": [...], "coefficients": [...],
///              "units": [...]},                                    (basis, iv_basis, basis+deltaf)
///    "deltaf": {"input": "snap"|"acceleration", "d", "b": [...], "a": [...], "stabilized"},
///    "mdi": {"theta": [...], "g0": {"zeros", "poles", "gain"}, "paper_d", "excluded_zeros", "plant_gain"},
///    "inverse": {"zeros", "poles", "gain", "preview_steps"}}       (zpetc, zmetc, nmpzitc)
/// "ilc_signal" controllers keep their u_ff as the stored signal "u_ff".
#include <optional>

#include "core/ff/controller.h"
#include "core/presets/presets.h"
#include "server/json/json_util.h"
#include "storage/records.h"

namespace fftune::server {

/// @param axis for the units of the basis coefficients.
Json controller_definition_to_json(const FeedforwardController& controller, const AxisModel& axis);

/// The core value of a stored controller. @throws ApiError 500 if the stored definition does not
/// decode (it was written by controller_definition_to_json).
FeedforwardController controller_from_record(const storage::ControllerRecord& record, const std::optional<Signal>& u_ff);

/// {"id","axis_id","kind","name","sample_time","definition","provenance","job_id","fit_error",
///  "evaluated_rms","evaluation_count","created_at","created_by","plots"}
Json controller_to_json(const storage::ControllerRecord& record);

/// A NewController for a core controller (definition, provenance, fit error).
storage::NewController new_controller(const FeedforwardController& controller, const AxisModel& axis, std::int64_t axis_id,
                                      const std::string& name, Json provenance, std::optional<double> fit_error,
                                      std::optional<std::int64_t> job_id, const std::string& created_by);

/// Basis term names ["acceleration", …] → terms. @throws ApiError 400 naming path[i] for an
/// unknown name, `path` for an empty or non-array value.
std::vector<BasisTerm> basis_terms_from_json(const Json& names, const std::string& path);

/// The plot names of a controller.
Json controller_plot_names(const storage::ControllerRecord& record);

}  // namespace fftune::server
