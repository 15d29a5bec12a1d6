// An axis's controller evaluations over time — the lab's answer to "does tuning keep improving
// this machine?": GET /api/v1/axes/{id}/evaluations (JSON or CSV) and its plot
// /api/v1/axes/{id}/plots/evaluations.png, the same rows in both.
#include <charconv>
#include <cmath>
#include <limits>
#include <map>

#include "server/api/api.h"
#include "server/api/evaluations.h"
#include "server/api/plot_support.h"
#include "server/http/problem.h"
#include "web/figures/ff_figures.h"

namespace fftune::server {
namespace {

constexpr int kDefaultLimit = 2000;
constexpr int kMaxLimit = 10000;

int limit_param(const Request& req) {
  const auto v = req.query_value("limit");
  if (!v) return kDefaultLimit;
  int limit = 0;
  const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), limit);
  if (ec != std::errc() || end != v->data() + v->size() || limit < 1 || limit > kMaxLimit) {
    throw ApiError::bad_request("limit must be an integer from 1 to " + std::to_string(kMaxLimit) + "; got '" + *v + "'", "limit");
  }
  return limit;
}

std::string number(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string optional_id(const std::optional<std::int64_t>& id) { return id ? std::to_string(*id) : ""; }

}  // namespace

std::string evaluation_source(const storage::ControllerEvaluationRecord& e) {
  try {
    const Json m = Json::parse(e.metrics_json.empty() ? "{}" : e.metrics_json);
    if (m.is_object() && m.value("source", "") == "lab") return "lab";
  } catch (const Json::exception&) {
  }
  return "sim";
}

std::vector<AxisEvaluation> axis_evaluations(App& app, std::int64_t axis_id, int limit) {
  std::vector<AxisEvaluation> out;
  std::map<std::int64_t, std::string> kinds;
  double best = std::numeric_limits<double>::infinity();
  for (auto& e : app.repo.list_axis_evaluations(axis_id, limit)) {
    auto it = kinds.find(e.controller_id);
    if (it == kinds.end()) {
      const auto c = app.repo.get_controller(e.controller_id);
      it = kinds.emplace(e.controller_id, c ? c->kind : "").first;
    }
    if (std::isfinite(e.rms)) best = std::min(best, e.rms);
    out.push_back({std::move(e), it->second, best});
  }
  return out;
}

void register_evaluations_api(Router& router, App& app) {
  router.get("/api/v1/axes/{id}/evaluations",
             "every controller evaluation on the axis, oldest first, with the best RMS so far (?limit= newest N, default 2000; CSV by "
             "Accept: text/csv or ?format=csv)",
             [&app](const Request& req) {
               const std::int64_t axis = req.path_id("id");
               if (!app.repo.get_axis(axis)) throw ApiError::not_found("axis " + std::to_string(axis) + " does not exist");
               const auto rows = axis_evaluations(app, axis, limit_param(req));
               if (req.accepts("text/csv")) {
                 std::string csv = "evaluation_id,created_at,controller_id,kind,source,reference_id,trial_id,job_id,rms,max_abs,best_rms_so_far\n";
                 for (const auto& r : rows) {
                   const auto& e = r.record;
                   csv += std::to_string(e.id) + "," + e.created_at + "," + std::to_string(e.controller_id) + "," + r.kind + "," +
                          evaluation_source(e) + "," + std::to_string(e.reference_id) + "," + optional_id(e.trial_id) + "," + optional_id(e.job_id) + "," + number(e.rms) +
                          "," + number(e.max_abs) + "," + number(r.best_so_far) + "\n";
                 }
                 return Response::text(200, "text/csv", csv);
               }
               Json items = Json::array();
               for (const auto& r : rows) {
                 const auto& e = r.record;
                 items.push_back({{"id", e.id}, {"created_at", e.created_at}, {"controller_id", e.controller_id}, {"kind", r.kind},
                                  {"source", evaluation_source(e)},
                                  {"reference_id", e.reference_id}, {"trial_id", e.trial_id ? Json(*e.trial_id) : Json(nullptr)},
                                  {"job_id", e.job_id ? Json(*e.job_id) : Json(nullptr)}, {"rms", number_or_null(e.rms)},
                                  {"max_abs", number_or_null(e.max_abs)}, {"best_rms_so_far", number_or_null(r.best_so_far)}});
               }
               return Response::json(200, Json{{"items", items}, {"total", items.size()}}.dump());
             });
}

Response evaluations_plot(App& app, const Request& req, const AxisView& axis) {
  std::vector<figures::EvaluationPoint> points;
  for (const auto& r : axis_evaluations(app, axis.record.id, limit_param(req))) points.push_back({r.kind, r.record.rms});
  if (points.empty()) throw ApiError::not_found("axis " + std::to_string(axis.record.id) + " has no controller evaluations yet");
  return figure_response(req, figures::evaluation_timeline_figure(points, axis.model->output_unit, axis.record.name + ": evaluated RMS error of its controllers",
                                                 size_of(req, 1000, 450)));
}

}  // namespace fftune::server
