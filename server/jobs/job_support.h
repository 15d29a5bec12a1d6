#pragma once
/// @file
/// What the job kinds share: loading the axis and reference a job names (validated, existence
/// included), the virtual stage a job runs on, and the mapping of core argument errors to 400s.
#include <utility>

#include "core/common/error.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/reference.h"
#include "server/app/app.h"
#include "server/http/problem.h"

namespace fftune::server {

/// Per-axis values as a JSON array (always an array, one entry per axis).
Json per_axis(const Eigen::VectorXd& v);

struct AxisAndReference {
  AxisView axis;
  storage::ReferenceRecord reference;
  Reference ref;
};

/// @throws ApiError 404 (axis), 422 naming `field` (reference missing or not fitting the axis).
AxisAndReference load_axis_and_reference(App& app, std::int64_t axis_id, std::int64_t reference_id,
                                         const std::string& field = "params.reference_id");

/// What a job's validation needs: the axis, and the reference's record (no signals) after
/// checking that it exists and fits the axis. Same errors as load_axis_and_reference.
std::pair<AxisView, storage::ReferenceRecord> check_axis_and_reference(App& app, std::int64_t axis_id, std::int64_t reference_id,
                                                                       const std::string& field = "params.reference_id");

/// The axis and reference record named by a job's params' axis_id and reference_id, validated
/// (existence included).
std::pair<AxisView, storage::ReferenceRecord> checked_axis_and_reference(App& app, const Json& params);

/// axis_id + reference_id of a job's params, validated (existence included).
std::pair<std::int64_t, std::int64_t> axis_reference_ids(App& app, const Json& params);

/// The stage a job runs on: the axis's virtual stage with a seed of its own.
VirtualStage job_stage(const AxisModel& axis, std::int64_t job_id);

/// Runs f, mapping fftune::InvalidArgument to a 400 naming "params.<field>".
template <typename F>
auto core_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), "params." + e.field());
  }
}

}  // namespace fftune::server
