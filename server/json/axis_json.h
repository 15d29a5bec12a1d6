#pragma once
/// @file
/// Axis definitions in JSON (DESIGN.md "POST /axes"):
///   {"name", "preset"[, "structure"][, "simulator": {"noise_std","seed"}]}  or
///   {"name", "sample_time", "plant", "feedback", "structure", "simulator"?, "units"?}
/// with "simulator": {"plant"?: model (default: the nominal plant), "noise_std"?: σ or [σ per
/// output], "seed"?: n, "disturbance"?: {"cogging_amplitude": a or [a per input],
/// "cogging_pitch": m}}, "units": {"input": "N", "output": "m"}.
/// The stored definition is the body without "name", normalized.

#include <string>

#include "core/presets/presets.h"
#include "server/json/json_util.h"
#include "storage/records.h"

namespace fftune::server {

/// A POST /axes body, validated: what to store, and the core model built from it.
struct NewAxisFromJson {
  storage::NewAxis axis;
  AxisModel model;
};

/// Validates a POST /axes body completely (builds the models).
/// @throws ApiError 400 naming the field.
NewAxisFromJson new_axis_from_json(const Json& body, const InputLimits& limits);

/// A PATCH applied: the changes to store, and the core model of the axis after them.
struct AxisUpdateFromJson {
  storage::AxisUpdate update;
  AxisModel model;
};

/// Applies a PATCH body (JSON merge patch of the definition; "name" renames) to a stored axis
/// and validates the result. @throws ApiError 400 naming the field.
AxisUpdateFromJson axis_update_from_json(const storage::AxisRecord& current, const Json& patch, const InputLimits& limits);

/// The core model of a stored definition. @throws ApiError 400/500 if it no longer builds.
AxisModel axis_model_from_definition(const std::string& name, const Json& definition, const InputLimits& limits);

/// "parallel" | "serial".
std::string structure_name(FeedforwardStructure s);

}  // namespace fftune::server
