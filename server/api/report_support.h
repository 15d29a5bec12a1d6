#pragma once
/// @file
/// What the HTML report builders share: number and length formatting with display units, figure
/// references to the PNG endpoints, document pages with their tables as CSV.
#include <map>
#include <optional>
#include <string>

#include "server/app/app.h"
#include "server/http/request.h"
#include "web/report/report_pages.h"

namespace fftune::server {

std::string fmt(double x, const char* format = "%.4g");
/// What a pipeline stage (result.stages[].name) is called: in a figure's legend (short), or in the
/// report's tables (which say more where the legend is short). Its name for a stage it lacks.
std::string stage_label(const std::string& name, bool in_table);
/// A length (number or per-axis array) in a display unit of `unit` ("12.3 nm").
std::string length_text(const Json& value, const std::string& unit);
double first_or_value(const Json& value, std::size_t i);
/// The figure `name` of the resource at `base` (e.g. "/api/v1/jobs/7"), with a 1.6× larger
/// rendering as its link and the plotted data (CSV) as its data link; `query` is appended to all
/// three ("&reference=1").
report::Figure figure(const std::string& base, const std::string& name, int width, int height, const std::string& caption,
                      const std::string& query = "");
/// The output unit of the axis, "m" if there is none.
std::string axis_unit(App& app, std::optional<std::int64_t> axis_id);
/// The axis's input unit ("" without an axis).
std::string axis_input_unit(App& app, std::optional<std::int64_t> axis_id);

/// A trials-table row (metrics in the axis's output unit, links to the error plot and the data).
report::TrialRow trial_row(const storage::TrialRecord& t, const std::string& axis_name, const std::string& reference,
                           const std::string& unit);

/// "name (#id)" of a reference; "? (#id)" for a deleted one.
std::string reference_label(storage::Repository& repo, std::int64_t id);

/// Reference names by id, each looked up once ("—" for none, "#id" for a deleted one).
class ReferenceNames {
 public:
  explicit ReferenceNames(storage::Repository& repo) : repo_(repo) {}
  std::string operator()(const std::optional<std::int64_t>& id);

 private:
  storage::Repository& repo_;
  std::map<std::int64_t, std::string> names_;
};

/// Percent-encoding of a query-string value (RFC 3986 unreserved characters kept).
std::string url_escape(const std::string& s);

/// One CSV line of the cells (quoted where a cell holds a comma, a quote or a line break).
std::string csv_line(const std::vector<std::string>& cells);

/// Serves a document page. Every table without a download link gets one: the page's own URL
/// with ?table=<i>&format=csv (i counts the page's tables in order); such a request gets that
/// table as CSV — the cells as shown, the header first — instead of the page (404 for an i the
/// page does not have).
Response document_response(const Request& req, report::DocumentView view);

/// An axis's ILC sessions, tuning sessions, jobs and controllers, newest first, `limit` rows each,
/// each list linking to the whole of it in the history (/reports?axis=…&section=…).
std::vector<report::ActivitySection> axis_activity(App& app, std::int64_t axis_id, int limit);

}  // namespace fftune::server
