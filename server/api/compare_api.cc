// Controllers side by side: GET /api/v1/compare (metrics, JSON or CSV), its figures
// /api/v1/compare/plots/{errors,spectrum}.png and the errors behind them (/api/v1/compare/errors).
#include <algorithm>
#include <cmath>
#include <set>

#include "server/api/api.h"
#include "server/api/controller_comparison.h"
#include "server/api/plot_support.h"
#include "server/http/problem.h"
#include "server/json/trial_json.h"
#include "web/figures/ff_figures.h"

namespace fftune::server {
namespace {

Json cell_json(const ComparisonCell& c) {
  Json j{{"controller_id", c.controller_id}, {"kind", c.kind}, {"label", c.label},
         {"trial_id", c.trial_id ? Json(*c.trial_id) : Json(nullptr)}, {"evaluated", c.error.has_value()}};
  if (c.error) {
    j["rms"] = c.rms;
    j["max_abs"] = c.max_abs;
    j["ma"] = c.ma;
    j["msd"] = c.msd;
  }
  return j;
}

Json best_json(const ComparisonReference& r, const std::optional<std::size_t>& b) {
  return b ? Json(r.cells[*b].controller_id) : Json(nullptr);
}

/// The one reference of a plot request.
Comparison one_reference(App& app, const Request& req) { return compare_controllers(app, comparison_request(req, "reference")); }

/// One curve per evaluated controller: the first controller of a kind in the method's colour, a
/// later one of the same kind in the first palette colour no other curve uses.
std::vector<figures::Curve> comparison_curves(const ComparisonReference& r) {
  std::vector<figures::Curve> curves;
  std::set<std::string> kinds;
  for (const auto& c : r.cells)
    if (c.error) kinds.insert(c.kind);
  std::vector<plot::Color> used;
  for (const auto& k : kinds) used.push_back(plot::method_color(k));
  std::set<std::string> seen;
  for (const auto& c : r.cells) {
    if (!c.error) continue;
    figures::Curve curve{c.label, c.kind, *c.error, std::nullopt};
    if (!seen.insert(c.kind).second) {
      for (std::size_t i = 0; i < 10; ++i) {
        const plot::Color candidate = plot::palette_color(i);
        if (std::find(used.begin(), used.end(), candidate) == used.end()) {
          curve.color = candidate;
          used.push_back(candidate);
          break;
        }
      }
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

}  // namespace

void register_compare_api(Router& router, App& app) {
  router.get("/api/v1/compare",
             "controllers of one axis side by side on references: RMS, max, MA, MSD, best marked "
             "(?controllers=1,2&references=3,4&source=sim|stored&window=210; CSV by Accept: text/csv or ?format=csv)",
             [&app](const Request& req) {
               const Comparison c = compare_controllers(app, comparison_request(req));
               if (req.accepts("text/csv")) return Response::text(200, "text/csv", comparison_csv(c));
               Json refs = Json::array();
               for (const auto& r : c.references) {
                 Json cells = Json::array();
                 for (const auto& cell : r.cells) cells.push_back(cell_json(cell));
                 refs.push_back({{"reference_id", r.reference_id}, {"name", r.name}, {"controllers", cells},
                                 {"best", {{"rms", best_json(r, r.best_rms)}, {"max_abs", best_json(r, r.best_max)},
                                           {"ma", best_json(r, r.best_ma)}, {"msd", best_json(r, r.best_msd)}}}});
               }
               return Response::json(200, Json{{"axis_id", c.axis.record.id}, {"source", c.request.source}, {"window", c.request.window},
                                               {"unit", c.axis.model->output_unit}, {"references", refs}}
                                              .dump());
             });
  router.get("/api/v1/compare/errors",
             "the error signals of a comparison on one reference (?controllers=&reference=&source=): CSV t, one column per controller",
             [&app](const Request& req) {
               const Comparison c = one_reference(app, req);
               const ComparisonReference& r = c.references.front();
               std::vector<std::pair<std::string, const Signal*>> columns;
               for (const auto& cell : r.cells)
                 if (cell.error) columns.push_back({"controller_" + std::to_string(cell.controller_id), &*cell.error});
               const std::string csv = signals_csv(columns, c.axis.record.sample_time_s);
               return Response::text(200, "text/csv", csv);
             });
  router.get("/api/v1/compare/plots/{name}",
             "a comparison's figure on one reference: errors.png (overlaid), spectrum.png (cumulative power spectra) "
             "(?controllers=&reference=&source=&width=&height=)",
             [&app](const Request& req) {
               const std::string name = req.path_params.at("name");
               if (name != "errors.png" && name != "spectrum.png") throw ApiError::not_found("compare plots: errors.png, spectrum.png");
               const Comparison c = one_reference(app, req);
               const ComparisonReference& r = c.references.front();
               const std::vector<figures::Curve> curves = comparison_curves(r);
               if (curves.empty()) throw ApiError::not_found("none of the controllers has a stored evaluation on reference " + std::to_string(r.reference_id));
               const std::string unit = c.axis.model->output_unit;
               const std::string title = c.axis.record.name + ", reference " + r.name;
               if (name == "spectrum.png") return figure_response(req, figures::cumulative_spectrum_figure(curves, unit, title + ": cumulative power spectrum of the error", size_of(req, 1000, 500)));
               return figure_response(req, figures::compare_errors_figure(curves, unit, title + ": tracking errors", size_of(req, 1000, 500)));
             });
}

}  // namespace fftune::server
