// Tuning sessions: iterative feedforward tuning task by task (server/app/tuning_service.h).

#include "core/common/error.h"

#include "server/api/api.h"
#include "server/io/formats.h"
#include "server/io/mat_trial.h"
#include "server/app/ilc_service.h"
#include "server/app/issued_feedforward.h"
#include "server/app/tuning_service.h"
#include "server/http/problem.h"
#include "server/jobs/job_runner.h"
#include "server/json/controller_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

constexpr std::int64_t kMaxId = std::int64_t{1} << 62;

Json session_json(App& app, const storage::TuningSessionRecord& s) { return tuning_session_to_json(s, app.repo.list_tuning_tasks(s.id)); }

storage::TuningSessionRecord require_tuning(App& app, std::int64_t id) {
  const auto s = app.repo.get_tuning_session(id);
  if (!s) throw ApiError::not_found("tuning session " + std::to_string(id) + " does not exist");
  return *s;
}

storage::ReferenceRecord require_reference(App& app, std::optional<std::int64_t> id, const std::string& field) {
  if (!id) throw ApiError::bad_request("required: the reference the task runs", field);
  auto r = app.repo.get_reference(*id, true);
  if (!r) throw ApiError::unprocessable("reference " + std::to_string(*id) + " does not exist", field);
  return *r;
}

}  // namespace

void register_tuning_api(Router& router, App& app) {
  router.post("/api/v1/axes/{id}/tuning-sessions", "start iterative feedforward tuning (IV basis, polynomial basis or MDI) on an axis",
              [&app](const Request& req) {
                const AxisView axis = app.axes.get(app.repo, req.path_id("id"), app.limits);
                const Json parameters = normalize_tuning_parameters(parse_object(req.body), axis);
                std::unique_ptr<IterativeTuner> probe;
                try {
                  probe = std::make_unique<IterativeTuner>(*axis.model, tuning_spec_from_json(parameters));
                } catch (const InvalidArgument& e) {
                  throw ApiError::unprocessable(e.reason(), e.field());
                }
                const Eigen::VectorXd& theta = probe->theta();
                storage::NewTuningSession n{axis.record.id, parameters.at("method"), parameters.at("stage"), dump(parameters),
                                            dump(std::vector<double>(theta.data(), theta.data() + theta.size())), "waiting_for_trial", req.user};
                const storage::TuningSessionRecord rec = app.repo.create_tuning_session(n);
                Response r = Response::json(201, dump(session_json(app, rec)));
                r.headers["Location"] = "/api/v1/tuning-sessions/" + std::to_string(rec.id);
                return r;
              });

  router.get("/api/v1/axes/{id}/tuning-sessions", "the axis's tuning sessions (filter: status)", [&app](const Request& req) {
    const std::int64_t axis = req.path_id("id");
    if (!app.repo.get_axis(axis)) throw ApiError::not_found("axis " + std::to_string(axis) + " does not exist");
    const auto [limit, offset] = page_params(req);
    storage::TuningSessionQuery q;
    q.limit = limit;
    q.offset = offset;
    q.axis_id = axis;
    q.status = req.query_value("status");
    const auto page = app.repo.list_tuning_sessions(q);
    Json items = Json::array();
    for (const auto& s : page.items) items.push_back(session_json(app, s));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.get("/api/v1/tuning-sessions/{id}", "a tuning session: state, θ and history", [&app](const Request& req) {
    return Response::json(200, dump(session_json(app, require_tuning(app, req.path_id("id")))));
  });

  router.get("/api/v1/tuning-sessions/{id}/feedforward", "the u_ff of the next task for ?reference_id= (JSON or CSV)", [&app](const Request& req) {
    LoadedTuning s = load_tuning(app, req.path_id("id"));
    const storage::ReferenceRecord ref = require_reference(app, id_param(req, "reference_id"), "reference_id");
    const Signal u = tuning_feedforward(app, s, ref, "reference_id", OverLimit::kRefuse);
    const IssuedFeedforward issued = issued_tuning(s.record.id, s.record.iteration, ref.id, u);
    if (req.accepts("text/csv")) {
      Response r = Response::text(200, "text/csv", feedforward_csv(u));
      r.headers["Fftune-Feedforward-Id"] = issued.id;
      r.headers["Fftune-Feedforward-Digest"] = issued.digest;
      return r;
    }
    Json out = {{"session_id", s.record.id}, {"iteration", s.record.iteration}, {"reference_id", ref.id},
                {"sample_time", u.sample_time_s()}, {"length", u.length()}, {"u_ff", channels_to_json(u.samples())}};
    out.update(issued.to_json());
    return Response::json(200, dump(out));
  });

  router.post("/api/v1/tuning-sessions/{id}/trials", "lab stage: upload the task just run (JSON with reference_id, or CSV with ?reference_id=)",
              [&app](const Request& req) {
                LoadedTuning s = load_tuning(app, req.path_id("id"));
                if (s.record.stage != "lab")
                  throw ApiError::bad_request("this session runs on the virtual stage; use POST /api/v1/tuning-sessions/" + std::to_string(s.record.id) + "/run",
                                              "stage");
                if (s.record.status != "waiting_for_trial")
                  throw ApiError::conflict("tuning session " + std::to_string(s.record.id) + " is " + s.record.status + ", not waiting for a trial");
                const SignalFormat format = upload_format(req);
                const bool json = format == SignalFormat::kJson;  // CSV and .mat name the reference in the query
                TrialUploadBody upload = json ? read_trial_upload(req.body, app.limits) : TrialUploadBody{Json::object(), std::nullopt};
                if (json) require_known_fields(upload.body, {"reference_id", "signals", "applied", "feedforward_id", "accept_mismatch"}, "");
                const AppliedClaim claim = applied_claim(req, json, upload.body);
                const std::optional<std::int64_t> ref_id =
                    json ? optional_integer(upload.body, "reference_id", "", 1, kMaxId) : id_param(req, "reference_id");
                const storage::ReferenceRecord ref = require_reference(app, ref_id, "reference_id");
                require_reference_fits(ref, s.axis.record, "reference_id");
                const TrialContext ctx{s.axis.record, *s.axis.model, &ref, app.limits};
                storage::NewTrial trial = format == SignalFormat::kMat   ? trial_from_mat(req.body, ctx, mat_map_of(req), Json::object())
                                          : format == SignalFormat::kCsv ? trial_from_csv(req.body, ctx)
                                                                         : trial_from_upload(std::move(upload), ctx);
                trial.created_by = req.user;
                // What the rig applied against what the session issued for this reference.
                const Signal issued_u = tuning_feedforward(app, s, ref, "reference_id", OverLimit::kRefuse);
                const IssuedFeedforward issued = issued_tuning(s.record.id, s.record.iteration, ref.id, issued_u);
                const AppliedCheck check = check_and_record_applied(trial, claim, issued_u, issued);
                const TrialSignals signals = trial_signals_of(trial, *s.axis.model);  // before trial is moved from
                const std::int64_t trial_id = learn_from_task(app, s, ref, signals, std::move(trial));
                Json out = session_json(app, require_tuning(app, s.record.id));
                out["trial_id"] = trial_id;
                if (check.mismatch) out["warning"] = check.warning;
                return Response::json(200, dump(out));
              }, BodyLimit::kSignals);

  router.post("/api/v1/tuning-sessions/{id}/run", "virtual stage: run tasks {\"schedule\":[{reference_id, iterations}]} as a job",
              [&app](const Request& req) {
                const std::int64_t id = req.path_id("id");
                require_tuning(app, id);
                Json params = parse_object(req.body);
                params["session_id"] = id;
                const storage::JobRecord job = app.jobs->submit("tuning_run", params, req.user).record;
                Response r = Response::json(202, dump({{"job_id", job.id}, {"status", job.status}, {"href", "/api/v1/jobs/" + std::to_string(job.id)}}));
                r.headers["Location"] = "/api/v1/jobs/" + std::to_string(job.id);
                return r;
              });

  router.post("/api/v1/tuning-sessions/{id}/controller",
              "store the session's θ as a candidate controller {\"name\"?, \"iteration\"?: the θ task k ran with (default: the current θ)}",
              [&app](const Request& req) {
                LoadedTuning s = load_tuning(app, req.path_id("id"));
                const Json body = req.body.empty() ? Json::object() : parse_object(req.body);
                require_known_fields(body, {"name", "iteration"}, "");
                const int current = s.record.iteration;
                const int iteration = static_cast<int>(optional_integer(body, "iteration", "", 0, current).value_or(current));
                if (iteration < current) {
                  // θ as task k ran with it (the history holds each task's θ).
                  s.tuner->restore(s.tuner->history()[static_cast<std::size_t>(iteration)].theta, s.tuner->history());
                }
                const std::string name = optional_string(body, "name", "").value_or(s.record.method + " tuning session " + std::to_string(s.record.id) +
                                                                                    ", task " + std::to_string(iteration));
                const Json provenance = {{"tuning_session_id", s.record.id}, {"iteration", iteration}, {"method", s.record.method},
                                         {"stage", s.record.stage}};
                const storage::ControllerRecord c = app.repo.create_controller(
                    new_controller(s.tuner->controller(), *s.axis.model, s.axis.record.id, name, provenance, std::nullopt, std::nullopt, req.user));
                Response r = Response::json(201, dump(controller_to_json(c)));
                r.headers["Location"] = "/api/v1/controllers/" + std::to_string(c.id);
                return r;
              });

  router.post("/api/v1/tuning-sessions/{id}/stop", "stop a tuning session (no further tasks)", [&app](const Request& req) {
    const storage::TuningSessionRecord s = require_tuning(app, req.path_id("id"));
    if (s.status == "running") throw ApiError::conflict("a job is running this session; cancel the job first");
    if (s.status == "waiting_for_trial") app.repo.set_tuning_session_status(s.id, "stopped", "stopped on request");
    return Response::json(200, dump(session_json(app, require_tuning(app, s.id))));
  });
}

}  // namespace fftune::server
