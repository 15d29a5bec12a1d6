#include "server/api/controller_comparison.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "core/common/error.h"
#include "core/ff/procedures.h"
#include "core/metrics/metrics.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

constexpr std::size_t kMaxControllers = 8;
constexpr std::size_t kMaxReferences = 4;

std::vector<std::int64_t> id_list(const Request& req, const std::string& name, std::size_t max) {
  const auto v = req.query_value(name);
  if (!v || v->empty()) throw ApiError::bad_request("give " + name + " as a comma-separated list of ids, e.g. ?" + name + "=1,2", name);
  std::vector<std::int64_t> ids;
  std::size_t at = 0;
  while (at <= v->size()) {
    const std::size_t comma = std::min(v->find(',', at), v->size());
    const std::string item = v->substr(at, comma - at);
    std::int64_t id = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || id < 1) {
      throw ApiError::bad_request(name + " must be positive ids separated by commas; '" + item + "' is not one", name);
    }
    if (std::find(ids.begin(), ids.end(), id) != ids.end()) throw ApiError::bad_request(name + " lists " + item + " twice", name);
    ids.push_back(id);
    at = comma + 1;
  }
  if (ids.size() > max) throw ApiError::bad_request("at most " + std::to_string(max) + " " + name + " side by side; got " + std::to_string(ids.size()), name);
  return ids;
}

double max_abs_of(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

std::optional<std::size_t> best_of(const std::vector<ComparisonCell>& cells, double ComparisonCell::*metric) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!cells[i].error || !std::isfinite(cells[i].*metric)) continue;
    if (!best || cells[i].*metric < cells[*best].*metric) best = i;
  }
  return best;
}

}  // namespace

ComparisonRequest comparison_request(const Request& req, const std::string& reference_param) {
  ComparisonRequest r;
  r.controller_ids = id_list(req, "controllers", kMaxControllers);
  r.reference_ids = id_list(req, reference_param, reference_param == "reference" ? 1 : kMaxReferences);
  if (auto s = req.query_value("source")) {
    if (*s != "sim" && *s != "stored") throw ApiError::bad_request("source must be 'sim' (run on the virtual stage now) or 'stored' (the newest stored evaluations); got '" + *s + "'", "source");
    r.source = *s;
  }
  r.moving = moving_window(req);
  return r;
}

Comparison compare_controllers(App& app, const ComparisonRequest& request) {
  std::vector<storage::ControllerRecord> records;
  for (const std::int64_t id : request.controller_ids) {
    auto c = app.repo.get_controller(id);
    if (!c) throw ApiError::bad_request("controller " + std::to_string(id) + " does not exist", "controllers");
    if (!records.empty() && c->axis_id != records.front().axis_id) {
      throw ApiError::bad_request("the controllers must belong to one axis: controller " + std::to_string(id) + " is on axis " +
                                      std::to_string(c->axis_id) + ", controller " + std::to_string(records.front().id) + " on axis " +
                                      std::to_string(records.front().axis_id),
                                  "controllers");
    }
    records.push_back(std::move(*c));
  }
  std::vector<FeedforwardController> controllers;
  for (const auto& c : records) {
    const auto u = c.kind == "ilc_signal" ? app.repo.get_controller_signal(c.id, "u_ff") : std::nullopt;
    controllers.push_back(controller_from_record(c, u));
  }
  Comparison out{app.axes.get(app.repo, records.front().axis_id, app.limits), request, {}};
  out.request.window = request.moving.at(out.axis.record.sample_time_s);
  for (const std::int64_t ref_id : request.reference_ids) {
    if (!app.repo.get_reference(ref_id, false)) throw ApiError::bad_request("reference " + std::to_string(ref_id) + " does not exist", "references");
    AxisAndReference ar = [&] {
      try {
        return load_axis_and_reference(app, out.axis.record.id, ref_id, "references");
      } catch (const ApiError& e) {  // 422 from the job helper: here the query parameter is at fault
        throw ApiError::bad_request(e.what(), "references");
      }
    }();
    ComparisonReference row{ref_id, ar.reference.name, {}, {}, {}, {}, {}};
    for (std::size_t i = 0; i < records.size(); ++i) {
      const auto& c = records[i];
      ComparisonCell cell{c.id, "#" + std::to_string(c.id) + " " + (c.name.empty() ? c.kind : c.name), c.kind, {}, {}};
      if (request.source == "sim") {
        // The same stage and noise realization for every controller on this reference.
        VirtualStage stage = job_stage(*out.axis.model, ref_id);
        try {
          cell.error = run_controller(controllers[i], stage, ar.ref, static_cast<std::uint64_t>(ref_id) * 7919u + 17u).e;
        } catch (const InvalidArgument& e) {
          throw ApiError::bad_request("controller " + std::to_string(c.id) + " on reference " + std::to_string(ref_id) + ": " + e.reason(),
                                      "references");
        }
      } else {
        const auto evaluations = app.repo.list_controller_evaluations(c.id);
        for (auto e = evaluations.rbegin(); e != evaluations.rend(); ++e) {
          if (e->reference_id != ref_id || !e->trial_id) continue;
          const auto trial = app.repo.get_trial(*e->trial_id, true);
          const Signal* err = trial ? find_signal(*trial, "e") : nullptr;
          if (!err) continue;
          cell.error = *err;
          cell.trial_id = e->trial_id;
          break;
        }
      }
      if (cell.error) {
        const ErrorMetrics m = error_metrics(*cell.error);
        cell.rms = m.rms(0);
        cell.max_abs = m.max_abs(0);
        cell.ma = max_abs_of(moving_average(*cell.error, out.request.window).channel(0));
        cell.msd = max_abs_of(moving_std(*cell.error, out.request.window).channel(0));
      }
      row.cells.push_back(std::move(cell));
    }
    row.best_rms = best_of(row.cells, &ComparisonCell::rms);
    row.best_max = best_of(row.cells, &ComparisonCell::max_abs);
    row.best_ma = best_of(row.cells, &ComparisonCell::ma);
    row.best_msd = best_of(row.cells, &ComparisonCell::msd);
    out.references.push_back(std::move(row));
  }
  return out;
}

std::string comparison_csv(const Comparison& c) {
  std::string csv = csv_line({"reference_id", "reference", "controller_id", "kind", "label", "source", "trial_id", "rms", "max_abs", "ma", "msd", "best"});
  for (const auto& r : c.references) {
    for (std::size_t i = 0; i < r.cells.size(); ++i) {
      const ComparisonCell& cell = r.cells[i];
      std::string best;
      auto mark = [&](const std::optional<std::size_t>& b, const char* name) {
        if (b && *b == i) best += (best.empty() ? "" : " ") + std::string(name);
      };
      mark(r.best_rms, "rms");
      mark(r.best_max, "max_abs");
      mark(r.best_ma, "ma");
      mark(r.best_msd, "msd");
      const bool has = cell.error.has_value();
      csv += csv_line({std::to_string(r.reference_id), r.name, std::to_string(cell.controller_id), cell.kind, cell.label, c.request.source,
                       cell.trial_id ? std::to_string(*cell.trial_id) : "", has ? fmt(cell.rms, "%.10g") : "", has ? fmt(cell.max_abs, "%.10g") : "",
                       has ? fmt(cell.ma, "%.10g") : "", has ? fmt(cell.msd, "%.10g") : "", best});
    }
  }
  return csv;
}

}  // namespace fftune::server
