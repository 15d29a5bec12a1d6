#pragma once
/// @file
/// References in JSON (DESIGN.md "POST /references"):
///   fourth_order: distance, velocity, acceleration, jerk, snap (SI), lead_in?, dwell? (s)
///   triangle:     period (s), amplitude (m, peak to peak), periods?, delay?, dwell?
///   star:         points?, outer_radius?, inner_ratio?, speed?, inner_acceleration?, lead_in?, dwell?
///                 (no shape parameters: the star of seed 002 Fig. 16)
///   samples:      position: [x…] or [[ch0…], [ch1…], …]
/// plus "name" and "sample_time" (s).

#include "core/trajectory/reference.h"
#include "server/json/json_util.h"
#include "storage/records.h"

namespace fftune::server {

/// Builds the reference and what to store. @throws ApiError 400 naming the field (including
/// "references longer than the configured maximum").
storage::NewReference new_reference_from_json(const Json& body, const InputLimits& limits);

/// @throws ApiError 400 naming `field` unless the reference has the axis's sample time and no more
///         channels than the axis has outputs.
void require_reference_fits(const storage::ReferenceRecord& reference, const storage::AxisRecord& axis, const std::string& field);

/// The Reference value of a stored record (with signals).
Reference reference_from_record(const storage::ReferenceRecord& record);

/// Metadata of a stored reference.
Json reference_to_json(const storage::ReferenceRecord& record);

/// {"sample_time", "position", "velocity", "acceleration", "jerk", "snap"}.
Json reference_signals_to_json(const storage::ReferenceRecord& record);

}  // namespace fftune::server
