#include "server/api/job_views.h"

#include <map>

#include "server/api/job_view_parts.h"
#include "server/http/problem.h"

namespace fftune::server {

JobView::JobView(App& app_, const storage::JobRecord& job_)
    : app(app_), job(job_), result(Json::parse(job_.result_json)) {
  if (job.axis_id && app.repo.get_axis(*job.axis_id)) axis = app.axes.get(app.repo, *job.axis_id, app.limits);
}

std::string JobView::base() const { return "/api/v1/jobs/" + std::to_string(job.id); }

std::string JobView::title() const {
  return "Job " + std::to_string(job.id) + " (" + job.kind + ")" + (axis ? " on " + axis->record.name : "");
}

std::string JobView::output_unit() const { return axis ? axis->model->output_unit : "m"; }

std::string JobView::input_unit(const std::string& fallback) const { return axis ? axis->model->input_unit : fallback; }

Signal JobView::signal(const std::string& name) const {
  auto s = app.repo.get_job_signal(job.id, name);
  if (!s) throw ApiError::not_found("job " + std::to_string(job.id) + " has no signal " + name);
  return *s;
}

const AxisView& JobView::require_axis(const std::string& what) const {
  if (!axis) throw ApiError::not_found(what + " needs the job's axis, and job " + std::to_string(job.id) + " has none");
  return *axis;
}

JobPlot JobViews::plot(std::string_view name) const {
  for (const auto& [n, draw] : plots)
    if (n == name) return draw;
  return nullptr;
}

std::string JobViews::plot_names() const {
  std::string out;
  for (const auto& p : plots) out += (out.empty() ? "" : ", ") + p.first + ".png";
  return out.empty() ? "none" : out;
}

namespace {

using namespace job_parts;

/// The table: every job kind the daemon registers (server/jobs) has a row, checked by
/// JobViewsTest.EveryKindHasViewsAndEveryListedPlotIsDrawn.
const std::map<std::string, JobViews, std::less<>>& table() {
  static const std::map<std::string, JobViews, std::less<>> t{
      {"pipeline",
       {pipeline_sections,
        {{"basis_fit", basis_fit_plot},
         {"deltaf_per_d", [](const JobView& j, const Request& q) { return deltaf_per_d_plot(j, q, j.result.at("deltaf")); }},
         {"deltaf_fit", [](const JobView& j, const Request& q) { return deltaf_fit_plot(j, q, "residual_signal"); }},
         {"errors", [](const JobView& j, const Request& q) { return stage_errors_plot(j, q, false); }},
         {"spectrum", [](const JobView& j, const Request& q) { return stage_errors_plot(j, q, true); }},
         {"bode", bode_plot}}}},
      {"ff_fit", {ff_fit_sections, {{"basis_fit", basis_fit_plot}, {"bode", bode_plot}}}},
      {"deltaf_search",
       {deltaf_search_sections,
        {{"deltaf_per_d", [](const JobView& j, const Request& q) { return deltaf_per_d_plot(j, q, j.result); }},
         {"deltaf_fit", [](const JobView& j, const Request& q) { return deltaf_fit_plot(j, q, "target"); }},
         {"bode", bode_plot}}}},
      {"evaluate",
       {evaluate_sections, {{"errors", [](const JobView& j, const Request& q) { return stored_errors_plot(j, q, false, "iv"); }}, {"bode", bode_plot}}}},
      {"iv_tuning",
       {[](const JobView& j, report::DocumentView& p) { tuning_sections(j, p, false); },
        {{"iterations", [](const JobView& j, const Request& q) { return history_plot(j, q, "iv"); }},
         {"errors", [](const JobView& j, const Request& q) { return stored_errors_plot(j, q, false, "iv"); }},
         {"bode", bode_plot}}}},
      {"mdi_ilc",
       {[](const JobView& j, report::DocumentView& p) { tuning_sections(j, p, true); },
        {{"iterations", [](const JobView& j, const Request& q) { return history_plot(j, q, "mdi"); }},
         {"errors", [](const JobView& j, const Request& q) { return stored_errors_plot(j, q, false, "mdi"); }},
         {"bode", bode_plot}}}},
      {"tuning_run",
       {[](const JobView& j, report::DocumentView& p) { tuning_sections(j, p, j.result.value("method", std::string()) == "mdi"); },
        {{"iterations", [](const JobView& j, const Request& q) { return history_plot(j, q, j.result.value("method", std::string("iv"))); }}}}},
      {"compare",
       {compare_sections,
        {{"iterations", compare_iterations_plot},
         {"errors", [](const JobView& j, const Request& q) { return stored_errors_plot(j, q, true, "iv"); }},
         {"bode", bode_plot}}}},
      {"q_bandwidth_search",
       {q_bandwidth_search_sections, {{"bandwidth_search", [](const JobView& j, const Request& q) { return bandwidth_search_plot(j, q, j.result); }}}}},
      {"wvtf",
       {wvtf_sections,
        {{"wvtf", [](const JobView& j, const Request& q) {
            return wvtf_plot(j, q, Json::parse(j.job.params_json).at("lti_bandwidth_hz").get<double>(), j.signal("error").sample_time_s());
          }}}}},
      {"ltv_q_tuning",
       {ltv_q_tuning_sections,
        {{"errors", ltv_errors_plot},
         {"profile", ltv_profile_plot},
         {"wvtf", [](const JobView& j, const Request& q) {
            return wvtf_plot(j, q, j.result.at("lti_bandwidth_hz").get<double>(), j.signal("lti_error").sample_time_s());
          }},
         {"contour", ltv_contour_plot},
         {"bandwidth_search", [](const JobView& j, const Request& q) {
            if (!j.result.contains("search")) throw ApiError::not_found("the job was given its LTI bandwidth: it ran no bandwidth search");
            return bandwidth_search_plot(j, q, j.result.at("search"));
          }}}}},
      {"ilc_run", {ilc_learning_sections, {}}},
      {"noilc", {ilc_learning_sections, {}}},
  };
  return t;
}

}  // namespace

const JobViews* job_views(std::string_view kind) {
  const auto& t = table();
  const auto it = t.find(kind);
  return it == t.end() ? nullptr : &it->second;
}

std::vector<std::string> job_view_kinds() {
  std::vector<std::string> kinds;
  for (const auto& [k, v] : table()) kinds.push_back(k);
  return kinds;
}

}  // namespace fftune::server
