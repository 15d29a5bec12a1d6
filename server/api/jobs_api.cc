#include <algorithm>
#include <chrono>
#include <thread>

#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/io/formats.h"
#include "server/io/mat_trial.h"
#include "server/jobs/job_runner.h"
#include "server/json/trial_json.h"

namespace fftune::server {

Json job_to_json(const storage::JobRecord& j, const std::vector<std::string>& signals) {
  Json out = {{"id", j.id},
              {"kind", j.kind},
              {"params", Json::parse(j.params_json)},
              {"axis_id", j.axis_id ? Json(*j.axis_id) : Json(nullptr)},
              {"status", j.status},
              {"progress", j.progress},
              {"message", j.message},
              {"attempts", j.attempts},
              {"worker", j.worker.empty() ? Json(nullptr) : Json(j.worker)},
              {"lease_expires_at", j.lease_expires_at.empty() ? Json(nullptr) : Json(j.lease_expires_at)},
              {"signals", signals},
              {"created_at", j.stamp.created_at},
              {"created_by", j.stamp.created_by},
              {"started_at", j.started_at.empty() ? Json(nullptr) : Json(j.started_at)},
              {"finished_at", j.finished_at.empty() ? Json(nullptr) : Json(j.finished_at)}};
  if (j.status == "failed" || j.status == "cancelled") out["error"] = j.error;
  if (j.status == "succeeded") out["result"] = Json::parse(j.result_json);
  return out;
}

namespace {

bool terminal(const std::string& status) { return status == "succeeded" || status == "failed" || status == "cancelled"; }

storage::JobRecord require_job(App& app, std::int64_t id) {
  const auto j = app.repo.get_job(id);
  if (!j) throw ApiError::not_found("job " + std::to_string(id) + " does not exist");
  return *j;
}

}  // namespace

void register_jobs_api(Router& router, App& app) {
  router.get("/api/v1/jobs/kinds", "the job kinds with the JSON Schemas of their params and result", [&app](const Request&) {
    Json items = Json::array();
    for (const auto& [name, kind] : app.jobs->kinds())
      items.push_back({{"kind", name}, {"summary", kind.summary}, {"params_schema", kind.schemas.params}, {"result_schema", kind.schemas.result}});
    return Response::json(200, dump({{"items", items}, {"total", items.size()}}));
  });

  router.post("/api/v1/jobs", "submit a job {\"kind\",\"params\"} → 202", [&app](const Request& req) {
    const Json body = parse_object(req.body);
    require_known_fields(body, {"kind", "params"}, "");
    const std::string kind = require_string(body, "kind", "", 64);
    const Json params = body.contains("params") ? body["params"] : Json::object();
    const Submitted submitted = app.jobs->submit(kind, params, req.user);
    Json answer = job_to_json(submitted.record, {});
    answer["estimate"] = submitted.cost.to_json();
    Response r = Response::json(202, dump(answer));
    r.headers["Location"] = "/api/v1/jobs/" + std::to_string(submitted.record.id);
    return r;
  }, BodyLimit::kSignals);

  router.get("/api/v1/jobs", "list jobs (filters: kind, status, axis_id)", [&app](const Request& req) {
    const auto [limit, offset] = page_params(req);
    storage::JobQuery q;
    q.limit = limit;
    q.offset = offset;
    q.kind = req.query_value("kind");
    q.status = req.query_value("status");
    q.axis_id = id_param(req, "axis_id");
    const auto page = app.repo.list_jobs(q);
    Json items = Json::array();
    for (const auto& j : page.items) items.push_back(job_to_json(j, {}));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.get("/api/v1/jobs/{id}", "a job's state; ?wait=S long-polls up to S s (≤ 60) for a terminal state", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    double wait = 0.0;
    if (auto w = req.query_value("wait")) {
      try {
        std::size_t used = 0;
        wait = std::stod(*w, &used);
        if (used != w->size() || !(wait >= 0) || wait > 60) throw std::invalid_argument("range");
      } catch (const std::exception&) {
        throw ApiError::bad_request("wait must be a number of seconds between 0 and 60", "wait");
      }
    }
    // Between reads, wait for one of this daemon's workers to finish a job (then look at once) or
    // for the poll interval (a job another daemon runs). Each look reads the status alone; the
    // whole record (parameters included: 400 KB for a 10⁴-sample explicit ΔF search) is read
    // once more when it is terminal. Re-reading the record every 50 ms took CPU from the searches,
    // and polling it every 250 ms instead made a job another daemon finished known up to 250 ms
    // late (bench/scaleout.py, docs/performance.md).
    constexpr auto kPoll = std::chrono::milliseconds(40);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
    std::uint64_t seen = app.jobs ? app.jobs->finished_count() : 0;
    storage::JobRecord job = require_job(app, id);
    bool waited = false;
    for (std::string status = job.status; !terminal(status) && std::chrono::steady_clock::now() < deadline; waited = true) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()) + std::chrono::milliseconds(1);
      if (app.jobs) {
        seen = app.jobs->wait_for_finish(seen, std::min(kPoll, left));
      } else {
        std::this_thread::sleep_for(std::min(kPoll, left));
      }
      const auto now_status = app.repo.get_job_status(id);
      if (!now_status) throw ApiError::not_found("job " + std::to_string(id) + " does not exist");
      status = *now_status;
    }
    if (waited) job = require_job(app, id);  // terminal now, or its progress at the deadline
    return Response::json(200, dump(job_to_json(job, app.repo.list_job_signal_names(id))));
  });

  router.post("/api/v1/jobs/{id}/cancel", "cancel a queued or running job", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    switch (app.repo.request_job_cancel(id)) {
      case storage::CancelOutcome::kNotFound:
        throw ApiError::not_found("job " + std::to_string(id) + " does not exist");
      case storage::CancelOutcome::kAlreadyFinished:
        throw ApiError::conflict("job " + std::to_string(id) + " has already finished");
      case storage::CancelOutcome::kCancelled:
      case storage::CancelOutcome::kRequested:
        break;
    }
    return Response::json(200, dump(job_to_json(require_job(app, id), {})));
  });

  router.get("/api/v1/jobs/{id}/signals/{name}", "a result signal of a job (JSON; CSV or MATLAB .mat by ?format= or Accept)",
             [&app](const Request& req) {
    const SignalFormat format = download_format(req);
    const std::int64_t id = req.path_id("id");
    const storage::JobRecord job = require_job(app, id);
    const std::string name = req.path_params.at("name");
    const auto s = app.repo.get_job_signal(id, name);
    if (!s) throw ApiError::not_found("job " + std::to_string(id) + " has no signal '" + name + "'");
    if (format == SignalFormat::kCsv) return Response::text(200, "text/csv", signals_csv({{name, &*s}}, s->sample_time_s()));
    if (format == SignalFormat::kMat) return mat_response(job_signal_to_mat(job, name, *s), "job-" + std::to_string(id) + "-" + name + ".mat");
    return Response::json(200, dump({{"name", name}, {"sample_time", s->sample_time_s()}, {"length", s->length()}, {"channels", s->channels()},
                                     {"values", channels_to_json(s->samples())}}));
  });
}

}  // namespace fftune::server
