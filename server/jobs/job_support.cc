#include "server/jobs/job_support.h"

#include "server/json/reference_json.h"

namespace fftune::server {

Json per_axis(const Eigen::VectorXd& v) { return vector_to_json(v); }

namespace {

std::pair<AxisView, storage::ReferenceRecord> axis_and_reference_record(App& app, std::int64_t axis_id, std::int64_t reference_id,
                                                                        const std::string& field, bool with_signals) {
  AxisView axis = app.axes.get(app.repo, axis_id, app.limits);
  auto r = app.repo.get_reference(reference_id, with_signals);
  if (!r) throw ApiError::unprocessable("reference " + std::to_string(reference_id) + " does not exist", field);
  require_reference_fits(*r, axis.record, field);
  return {std::move(axis), std::move(*r)};
}

}  // namespace

AxisAndReference load_axis_and_reference(App& app, std::int64_t axis_id, std::int64_t reference_id, const std::string& field) {
  auto [axis, record] = axis_and_reference_record(app, axis_id, reference_id, field, true);
  Reference ref = reference_from_record(record);
  return {std::move(axis), std::move(record), std::move(ref)};
}

std::pair<AxisView, storage::ReferenceRecord> check_axis_and_reference(App& app, std::int64_t axis_id, std::int64_t reference_id,
                                                                       const std::string& field) {
  return axis_and_reference_record(app, axis_id, reference_id, field, false);
}

std::pair<AxisView, storage::ReferenceRecord> checked_axis_and_reference(App& app, const Json& p) {
  const std::int64_t axis = require_integer(p, "axis_id", "params", 1, std::int64_t{1} << 62);
  const std::int64_t ref = require_integer(p, "reference_id", "params", 1, std::int64_t{1} << 62);
  if (!app.repo.get_axis(axis)) throw ApiError::unprocessable("axis " + std::to_string(axis) + " does not exist", "params.axis_id");
  return check_axis_and_reference(app, axis, ref);
}

std::pair<std::int64_t, std::int64_t> axis_reference_ids(App& app, const Json& p) {
  const auto [axis, reference] = checked_axis_and_reference(app, p);
  return {axis.record.id, reference.id};
}

VirtualStage job_stage(const AxisModel& axis, std::int64_t job_id) {
  VirtualStageConfig c = axis.simulator;
  c.seed = axis.simulator.seed * 1000003ull + static_cast<std::uint64_t>(job_id) * 7919ull;
  return VirtualStage(c);
}

}  // namespace fftune::server
