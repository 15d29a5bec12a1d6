// A job's report page (/reports/jobs/{id}) and its plots (/api/v1/jobs/{id}/plots/{name}.png):
// what every job shows, then what its kind shows, from the job-view table (job_views.h).
#include <string>
#include <string_view>

#include "server/api/api.h"
#include "server/api/job_views.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

Response job_page(App& app, const Request& req) {
  std::int64_t id = 0;
  try {
    id = req.path_id("id");
  } catch (const ApiError&) {
    return Response::html(404, report::render_message("Job not found", "There is no job '" + req.path_params.at("id") + "'."));
  }
  const auto job = app.repo.get_job(id);
  if (!job) return Response::html(404, report::render_message("Job not found", "There is no job " + std::to_string(id) + "."));
  const bool running = job->status == "queued" || job->status == "running";
  report::DocumentView v;
  v.title = "Job " + std::to_string(id) + ": " + job->kind;
  v.refresh_seconds = running ? 2 : 0;
  v.facts = {{"status", job->status + (running ? " (" + fmt(100.0 * job->progress, "%.0f") + " %)" : "")},
             {"message", job->message.empty() ? "—" : job->message},
             {"parameters", job->params_json},
             {"created", job->stamp.created_at + " by " + job->stamp.created_by},
             {"started", job->started_at.empty() ? "—" : job->started_at},
             {"finished", job->finished_at.empty() ? "—" : job->finished_at}};
  if (!job->error.empty()) v.facts.push_back({"error", job->error});
  v.links = {{"job (JSON)", "/api/v1/jobs/" + std::to_string(id)}};
  if (job->axis_id) v.links.push_back({"axis " + std::to_string(*job->axis_id), "/reports/axes/" + std::to_string(*job->axis_id)});
  if (job->status != "succeeded") return document_response(req, std::move(v));
  if (const JobViews* views = job_views(job->kind); views && views->sections) views->sections(JobView(app, *job), v);
  return document_response(req, std::move(v));
}

Response job_plot(App& app, const Request& req) {
  const std::int64_t id = req.path_id("id");
  const std::string name = req.path_params.at("name");
  const auto job = app.repo.get_job(id);
  if (!job) throw ApiError::not_found("job " + std::to_string(id) + " does not exist");
  if (job->status != "succeeded") throw ApiError::not_found("job " + std::to_string(id) + " is " + job->status + ": no plots yet");
  const JobViews* views = job_views(job->kind);
  const std::string_view stem = name.size() > 4 && name.ends_with(".png") ? std::string_view(name).substr(0, name.size() - 4) : std::string_view();
  const JobPlot draw = views && !stem.empty() ? views->plot(stem) : nullptr;
  if (!draw) {
    throw ApiError::not_found("job " + std::to_string(id) + " (" + job->kind + ") has no plot " + name + "; its kind's plots: " +
                              (views ? views->plot_names() : std::string("none")));
  }
  return draw(JobView(app, *job), req);
}

}  // namespace

void register_job_pages(Router& router, App& app) {
  router.get("/reports/jobs/{id}", "a job, laid out by kind (HTML; refreshes while it runs)", [&app](const Request& req) { return job_page(app, req); });
  router.get("/api/v1/jobs/{id}/plots/{name}", "a job's plot (names in its result's \"plots\")", [&app](const Request& req) { return job_plot(app, req); });
}

}  // namespace fftune::server
