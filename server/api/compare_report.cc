// /reports/compare?controllers=…&references=…: several controllers of one axis side by side on the
// same references — per reference a table of RMS, max |e|, MA and MSD (best marked, CSV download)
// and the overlaid errors and cumulative power spectra (figures link their data). A malformed
// request gets the page back with the message (400), never a 500.
#include "server/api/api.h"
#include "server/api/controller_comparison.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

/// The query string of the comparison, without the references (each figure names one).
std::string controllers_query(const ComparisonRequest& r) {
  std::string ids;
  for (const auto id : r.controller_ids) ids += (ids.empty() ? "" : ",") + std::to_string(id);
  return "controllers=" + ids + "&source=" + r.source + "&window=" + std::to_string(r.window);
}

std::string references_query(const ComparisonRequest& r) {
  std::string ids;
  for (const auto id : r.reference_ids) ids += (ids.empty() ? "" : ",") + std::to_string(id);
  return "references=" + ids;
}

Response compare_page(App& app, const Request& req) {
  Comparison c;
  try {
    c = compare_controllers(app, comparison_request(req));
  } catch (const ApiError& e) {
    return Response::html(400, report::render_message("Cannot compare these controllers",
                                                      std::string(e.what()) + (e.field().empty() ? "" : " (parameter '" + e.field() + "')") +
                                                          ". Example: /reports/compare?controllers=3,4&references=1,2"));
  }
  const std::string unit = c.axis.model->output_unit;
  const std::string query = controllers_query(c.request);
  report::DocumentView v;
  v.title = "Controllers side by side on " + c.axis.record.name;
  v.subtitle = c.request.source == "sim"
                   ? "Each controller run now on the axis's virtual stage, with the same measurement noise on a reference for every controller."
                   : "Each controller's newest stored evaluation on the reference (an empty row: not evaluated there).";
  v.facts = {{"axis", c.axis.record.name + " (#" + std::to_string(c.axis.record.id) + ")"},
             {"source", c.request.source == "sim" ? "virtual stage, now (not stored)" : "stored evaluations"},
             {"MA / MSD", "largest |moving average| and largest moving standard deviation over " + std::to_string(c.request.window) +
                              " samples (seed 000 eq. 17–18)"},
             {"best", "★ marks the smallest value in each column"}};
  v.links = {{"axis", "/reports/axes/" + std::to_string(c.axis.record.id)},
             {"as JSON", "/api/v1/compare?" + query + "&" + references_query(c.request)},
             {c.request.source == "sim" ? "the stored evaluations instead" : "run on the virtual stage instead",
              "/reports/compare?" + query.substr(0, query.find("&source=")) + "&source=" + (c.request.source == "sim" ? "stored" : "sim") +
                  "&window=" + std::to_string(c.request.window) + "&" + references_query(c.request)}};
  for (const std::int64_t id : c.request.controller_ids) v.links.push_back({"controller #" + std::to_string(id), "/reports/controllers/" + std::to_string(id)});
  for (const auto& r : c.references) {
    report::Table t;
    t.headers = {"controller", "kind", "trial", "RMS error", "max |e|", "max |MA|", "max MSD"};
    t.numeric = {false, false, false, true, true, true, true};
    t.csv_href = "/api/v1/compare?" + query + "&references=" + std::to_string(r.reference_id) + "&format=csv";
    for (std::size_t i = 0; i < r.cells.size(); ++i) {
      const ComparisonCell& cell = r.cells[i];
      auto value = [&](double x, const std::optional<std::size_t>& best) {
        if (!cell.error) return std::string("—");
        return length_text(Json(x), unit) + (best && *best == i ? " ★" : "");
      };
      t.rows.push_back({cell.label, cell.kind, cell.trial_id ? "#" + std::to_string(*cell.trial_id) : (cell.error ? "simulated" : "not evaluated"),
                        value(cell.rms, r.best_rms), value(cell.max_abs, r.best_max), value(cell.ma, r.best_ma), value(cell.msd, r.best_msd)});
    }
    report::Section s{"Reference " + r.name + " (#" + std::to_string(r.reference_id) + ")", "", {}, {t}, {}};
    const bool any = r.best_rms.has_value();
    if (any) {
      const std::string one = "&reference=" + std::to_string(r.reference_id);
      report::Figure errors = figure("/api/v1/compare", "errors", 1000, 500, "Tracking error of each controller, overlaid.", "&" + query + one);
      errors.data_href = "/api/v1/compare/errors?" + query + one;
      report::Figure spectrum = figure("/api/v1/compare", "spectrum", 1000, 500,
                                       "Cumulative power spectrum of each error: where in frequency the error power is.", "&" + query + one);
      spectrum.data_href = errors.data_href;
      s.figures = {errors, spectrum};
    } else {
      s.text = "None of these controllers has a stored evaluation on this reference.";
    }
    v.sections.push_back(std::move(s));
  }
  return document_response(req, std::move(v));
}

}  // namespace

void register_compare_report(Router& router, App& app) {
  router.get("/reports/compare", "controllers side by side on references (HTML; ?controllers=1,2&references=3&source=sim|stored&window=)",
             [&app](const Request& req) { return compare_page(app, req); });
}

}  // namespace fftune::server
