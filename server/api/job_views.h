#pragma once
/// @file
/// What each job kind shows: the sections of its report page (GET /reports/jobs/{id}) and its
/// plots (GET /api/v1/jobs/{id}/plots/{name}.png), in one table by kind name (job_views.cc). The
/// job page and the plot route (job_pages.cc) look the kind up there; neither tests a kind's name. The sections
/// and plots themselves are in ff_reports.cc, ilc_reports.cc, ff_plots.cc and ilc_plots.cc
/// (declared in job_view_parts.h).
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/app/app.h"
#include "server/http/request.h"
#include "web/report/report_pages.h"

namespace fftune::server {

/// A succeeded job as its views read it.
struct JobView {
  /// Loads the job's axis when it still exists. `job` must outlive the view.
  JobView(App& app, const storage::JobRecord& job);

  App& app;
  const storage::JobRecord& job;
  Json result;                   ///< JobRecord::result_json parsed (the params are not: an explicit
                                 ///< deltaf_search holds its arrays there; read them where needed)
  std::optional<AxisView> axis;  ///< none for an explicit deltaf_search, or a deleted axis

  /// "/api/v1/jobs/{id}": where the job's plots are.
  std::string base() const;
  /// "Job 7 (pipeline) on dai-x": the start of every plot title.
  std::string title() const;
  /// The axis's output unit, "m" without an axis.
  std::string output_unit() const;
  /// The axis's input unit, `fallback` without an axis.
  std::string input_unit(const std::string& fallback) const;
  /// The job's stored signal `name`. @throws ApiError 404 naming it.
  Signal signal(const std::string& name) const;
  /// The axis. @throws ApiError 404 saying that the plot `what` needs one.
  const AxisView& require_axis(const std::string& what) const;
};

/// Adds a succeeded job's sections to its report page.
using JobSections = void (*)(const JobView& job, report::DocumentView& page);
/// One plot of a succeeded job. @throws ApiError 404 where the job has no such data.
using JobPlot = Response (*)(const JobView& job, const Request& req);

struct JobViews {
  JobSections sections = nullptr;
  /// By name without ".png", in the order a reader meets them.
  std::vector<std::pair<std::string, JobPlot>> plots;

  /// The plot `name` (without ".png"); null if the kind has none of that name.
  JobPlot plot(std::string_view name) const;
  /// "basis_fit.png, errors.png": the names, for a 404's message.
  std::string plot_names() const;
};

/// The views of `kind`; null for a kind the table does not have.
const JobViews* job_views(std::string_view kind);
/// Every kind of the table, sorted.
std::vector<std::string> job_view_kinds();

}  // namespace fftune::server
