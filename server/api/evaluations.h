#pragma once
/// @file
/// An axis's controller evaluations in the order they ran, with the best RMS so far — shared by
/// the evaluations endpoint, its plot and the axis report page (evaluations_api.cc).
#include <string>
#include <vector>

#include "server/app/app.h"
#include "server/http/request.h"

namespace fftune::server {

struct AxisEvaluation {
  storage::ControllerEvaluationRecord record;
  std::string kind;          ///< the controller's kind ("" if it was deleted meanwhile)
  double best_so_far;        ///< smallest finite RMS up to and including this one (∞ if none)
};

/// "lab" for an evaluation a rig's uploaded trial made (its metrics say so), "sim" for one the
/// virtual stage ran (evaluate, pipeline, tuning jobs).
std::string evaluation_source(const storage::ControllerEvaluationRecord& evaluation);

/// The newest `limit` evaluations of the axis's controllers, oldest first.
std::vector<AxisEvaluation> axis_evaluations(App& app, std::int64_t axis_id, int limit);

/// GET /api/v1/axes/{id}/plots/evaluations.png (?limit=, ?width=, ?height=). @throws ApiError 404
/// if the axis has no evaluations, 400 for a bad limit or size.
Response evaluations_plot(App& app, const Request& req, const AxisView& axis);

}  // namespace fftune::server
