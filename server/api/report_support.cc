#include "server/api/report_support.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "web/figures/display_units.h"
#include "web/plot/csv_cell.h"

namespace fftune::server {

std::string fmt(double x, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string stage_label(const std::string& name, bool in_table) {
  struct Label {
    const char* name;
    const char* legend;
    const char* table;
  };
  static constexpr Label kLabels[] = {
      {"no_feedforward", "no feedforward", "no feedforward (feedback only)"},
      {"basis", "acc/jerk/snap", "acc/jerk/snap"},
      {"basis+ilc", "acc/jerk/snap + ILC", "acc/jerk/snap + ILC (training reference only)"},
      {"basis+deltaf", "acc/jerk/snap + ΔF", "acc/jerk/snap + ΔF"},
      {"basis+training_ilc", "acc/jerk/snap + the training reference's ILC signal (seed 000 Fig. 9b e2)",
       "acc/jerk/snap + the training reference's ILC signal (seed 000 Fig. 9b e2)"},
      {"basis+deltaf_d0", "acc/jerk/snap + ΔF with d = 0 (seed 000 Fig. 9a e3)", "acc/jerk/snap + ΔF with d = 0 (seed 000 Fig. 9a e3)"},
  };
  for (const Label& l : kLabels)
    if (name == l.name) return in_table ? l.table : l.legend;
  return name;
}

std::string length_text(const Json& v, const std::string& unit) {
  if (v.is_number()) return figures::format_with_unit(v.get<double>(), figures::display_unit(std::abs(v.get<double>()), unit));
  if (v.is_null()) return "—";
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + length_text(x, unit);
  return out;
}

double first_or_value(const Json& v, std::size_t i) { return v.is_number() ? v.get<double>() : v.at(i).get<double>(); }

report::Figure figure(const std::string& base, const std::string& name, int w, int h, const std::string& caption, const std::string& query) {
  return {base + "/plots/" + name + ".png?width=" + std::to_string(w) + "&height=" + std::to_string(h) + query,
          base + "/plots/" + name + ".png?width=" + std::to_string(w * 8 / 5) + "&height=" + std::to_string(h * 8 / 5) + query,
          base + "/plots/" + name + ".png?format=csv" + query,
          caption,
          caption,
          w,
          h};
}

report::TrialRow trial_row(const storage::TrialRecord& t, const std::string& axis_name, const std::string& reference,
                           const std::string& unit) {
  const Json metrics = Json::parse(t.metrics_json);
  const std::string base = "/api/v1/trials/" + std::to_string(t.id);
  return {std::to_string(t.id),
          axis_name,
          "/reports/axes/" + std::to_string(t.axis_id),
          reference,
          t.source,
          std::to_string(t.length),
          length_text(metrics.value("rms", Json()), unit),
          length_text(metrics.value("max", Json()), unit),
          t.stamp.created_at,
          base + "/plots/error.png?width=800&height=400",
          base + "/plots/error.png?width=1600&height=800",
          base + "/signals?format=csv",
          base + "/signals"};
}

std::string reference_label(storage::Repository& repo, std::int64_t id) {
  const auto r = repo.get_reference(id, false);
  return (r ? r->name : std::string("?")) + " (#" + std::to_string(id) + ")";
}

std::string ReferenceNames::operator()(const std::optional<std::int64_t>& id) {
  if (!id) return "—";
  auto it = names_.find(*id);
  if (it == names_.end()) {
    const auto r = repo_.get_reference(*id, false);
    it = names_.emplace(*id, r ? r->name : "#" + std::to_string(*id)).first;
  }
  return it->second;
}

std::string url_escape(const std::string& s) {
  std::string out;
  for (const unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      out += b;
    }
  }
  return out;
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + plot::csv_cell(cells[i]);
  return line + "\n";
}

Response document_response(const Request& req, report::DocumentView view) {
  std::string others;  // the page's own query, without table/format
  for (const auto& [k, v] : req.query)
    if (k != "table" && k != "format") others += "&" + url_escape(k) + "=" + url_escape(v);
  const auto wanted = req.query_value("table");
  int index = 0;
  for (auto& section : view.sections) {
    for (auto& table : section.tables) {
      if (wanted && *wanted == std::to_string(index)) {
        std::string csv = csv_line(table.headers);
        for (const auto& row : table.rows) csv += csv_line(row);
        return Response::text(200, "text/csv", csv);
      }
      if (table.csv_href.empty()) table.csv_href = req.path + "?table=" + std::to_string(index) + "&format=csv" + others;
      ++index;
    }
  }
  if (wanted) {
    return Response::html(404, report::render_message("No such table", "This page has " + std::to_string(index) + " tables (0 … " +
                                                                           std::to_string(index - 1) + "); there is no table '" + *wanted + "'."));
  }
  return Response::html(200, report::render_document(view));
}

std::string axis_unit(App& app, std::optional<std::int64_t> axis_id) {
  if (!axis_id || !app.repo.get_axis(*axis_id)) return "m";
  return app.axes.get(app.repo, *axis_id, app.limits).model->output_unit;
}

std::string axis_input_unit(App& app, std::optional<std::int64_t> axis_id) {
  if (!axis_id || !app.repo.get_axis(*axis_id)) return "";
  return app.axes.get(app.repo, *axis_id, app.limits).model->input_unit;
}

}  // namespace fftune::server
