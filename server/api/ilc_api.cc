#include "core/common/error.h"
#include "core/ilc/rest_needs.h"
#include "server/api/api.h"
#include "server/io/formats.h"
#include "server/io/mat_trial.h"
#include "server/app/ilc_service.h"
#include "server/app/issued_feedforward.h"
#include "server/http/problem.h"
#include "server/jobs/job_runner.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

Json session_json(App& app, const storage::IlcSessionRecord& s) { return ilc_session_to_json(s, app.repo.list_ilc_iterations(s.id)); }

storage::IlcSessionRecord require_session(App& app, std::int64_t id) {
  const auto s = app.repo.get_ilc_session(id);
  if (!s) throw ApiError::not_found("ILC session " + std::to_string(id) + " does not exist");
  return *s;
}

}  // namespace

void register_ilc_api(Router& router, App& app) {
  router.post("/api/v1/axes/{id}/ilc-sessions", "start an ILC session on an axis and reference", [&app](const Request& req) {
    const AxisView axis = app.axes.get(app.repo, req.path_id("id"), app.limits);
    const Json body = parse_object(req.body);
    const std::int64_t ref_id = require_integer(body, "reference_id", "", 1, std::int64_t{1} << 62);
    const auto ref = app.repo.get_reference(ref_id, true);
    if (!ref) throw ApiError::unprocessable("reference " + std::to_string(ref_id) + " does not exist", "reference_id");
    require_reference_fits(*ref, axis.record, "reference_id");
    const Json parameters = normalize_ilc_parameters(body, *axis.model, ref->length);
    // Build the learner once: the model must be invertible by the chosen algorithm.
    const Reference reference = reference_from_record(*ref);
    const int channels = axis.model->structure == FeedforwardStructure::kParallel ? axis.record.inputs : axis.record.outputs;
    const Signal base = base_feedforward(app, parameters, axis, reference);
    try {
      IlcLearner probe(*axis.model, reference, ilc_settings_from_json(parameters, axis.record.sample_time_s, ref->length), base);
    } catch (const InvalidArgument& e) {
      // A parameter out of range is a bad request; a model the algorithm cannot invert is not.
      if (e.field() == "plant" || e.field() == "algorithm") throw ApiError::unprocessable(e.reason(), e.field());
      throw ApiError::bad_request(e.reason(), e.field());
    }
    storage::NewIlcSession s{axis.record.id, ref_id, parameters.at("stage"), parameters.at("algorithm"), dump(parameters), "waiting_for_trial",
                             Signal::zeros(ref->length, channels, axis.record.sample_time_s), req.user};
    const storage::IlcSessionRecord rec = app.repo.create_ilc_session(s);
    Json out = session_json(app, rec);
    // A reference without the rest the loop needs (issue 18 item 4): said when the session starts.
    if (axis.model->plant.is_siso()) {
      try {
        const RestNeeds needs = rest_needs(*axis.model, reference);
        if (const std::string missing = needs.describe(axis.record.sample_time_s); !missing.empty()) {
          out["warnings"] = {missing + ": the learned feedforward cannot anticipate the move's first samples (it would need pre-actuation)" +
                             std::string(needs.dwell_missing() > 0 ? ", and the trial ends before the loop settles (an end transient the learning inherits)" : "") +
                             "; give the reference " + std::to_string(needs.lead_in_missing()) + " more samples at rest before the move and " +
                             std::to_string(needs.dwell_missing()) + " after it"};
        }
      } catch (const InvalidArgument&) {  // no inverse of T_c: the learner said what it could
      }
    }
    Response r = Response::json(201, dump(out));
    r.headers["Location"] = "/api/v1/ilc-sessions/" + std::to_string(rec.id);
    return r;
  });

  router.get("/api/v1/axes/{id}/ilc-sessions", "the axis's ILC sessions (filter: status)", [&app](const Request& req) {
    const std::int64_t axis_id = req.path_id("id");
    if (!app.repo.get_axis(axis_id)) throw ApiError::not_found("axis " + std::to_string(axis_id) + " does not exist");
    const auto [limit, offset] = page_params(req);
    storage::IlcSessionQuery q;
    q.limit = limit;
    q.offset = offset;
    q.axis_id = axis_id;
    q.status = req.query_value("status");
    const auto page = app.repo.list_ilc_sessions(q);
    Json items = Json::array();
    for (const auto& s : page.items) items.push_back(session_json(app, s));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.get("/api/v1/ilc-sessions/{id}", "an ILC session: state and history", [&app](const Request& req) {
    return Response::json(200, dump(session_json(app, require_session(app, req.path_id("id")))));
  });

  router.get("/api/v1/ilc-sessions/{id}/feedforward", "the feedforward to apply in the next trial (JSON or CSV)", [&app](const Request& req) {
    const StoredSession s = stored_session(app, req.path_id("id"));
    const Signal u = issued_feedforward(app, s);
    const IssuedFeedforward issued = issued_ilc(s.record.id, s.record.iteration, u);
    if (req.accepts("text/csv")) {
      Response r = Response::text(200, "text/csv", feedforward_csv(u));
      r.headers["Fftune-Feedforward-Id"] = issued.id;
      r.headers["Fftune-Feedforward-Digest"] = issued.digest;
      return r;
    }
    Json out = {{"session_id", s.record.id},
                {"iteration", s.record.iteration},
                {"status", s.record.status},
                {"sample_time", u.sample_time_s()},
                {"length", u.length()},
                {"channels", u.channels()},
                {"u_ff", channels_to_json(u.samples())}};
    out.update(issued.to_json());
    return Response::json(200, dump(out));
  });

  router.post("/api/v1/ilc-sessions/{id}/trials", "lab stage: upload the trial just run with the session's feedforward", [&app](const Request& req) {
    LoadedSession s = load_session(app, req.path_id("id"));
    if (s.record.stage != "lab") {
      throw ApiError::bad_request("this session runs on the virtual stage; use POST /api/v1/ilc-sessions/" + std::to_string(s.record.id) + "/run", "stage");
    }
    if (s.record.status != "waiting_for_trial") {
      throw ApiError::conflict("ILC session " + std::to_string(s.record.id) + " is " + s.record.status + ", not waiting for a trial");
    }
    const TrialContext ctx{s.axis.record, *s.axis.model, &s.reference, app.limits};
    const SignalFormat format = upload_format(req);
    TrialUploadBody upload = format == SignalFormat::kJson ? read_trial_upload(req.body, app.limits) : TrialUploadBody{Json::object(), std::nullopt};
    if (format == SignalFormat::kJson) require_known_fields(upload.body, {"signals", "applied", "feedforward_id", "accept_mismatch"}, "");
    const AppliedClaim claim = applied_claim(req, format == SignalFormat::kJson, upload.body);
    storage::NewTrial trial = format == SignalFormat::kMat   ? trial_from_mat(req.body, ctx, mat_map_of(req), Json::object())
                              : format == SignalFormat::kCsv ? trial_from_csv(req.body, ctx)
                                                             : trial_from_upload(std::move(upload), ctx);
    trial.created_by = req.user;
    if (s.record.algorithm == "tc_inversion") {
      bool has_ufb = false;
      for (const auto& sig : trial.signals) has_ufb = has_ufb || sig.name == "u_fb";
      if (!has_ufb) throw ApiError::bad_request("tc_inversion learns from the feedback control signal: upload u_fb", "signals.u_fb");
    }
    const Signal issued_u = s.learner->feedforward();
    const IssuedFeedforward issued = issued_ilc(s.record.id, s.record.iteration, issued_u);
    const AppliedCheck check = check_and_record_applied(trial, claim, issued_u, issued);
    const TrialSignals signals = trial_signals_of(trial, *s.axis.model);
    const std::int64_t trial_id = learn_from_trial(app, s, signals, std::move(trial), !check.mismatch);
    Json out = session_json(app, require_session(app, s.record.id));
    out["trial_id"] = trial_id;
    if (check.mismatch) out["warning"] = check.warning;
    return Response::json(200, dump(out));
  }, BodyLimit::kSignals);

  router.post("/api/v1/ilc-sessions/{id}/run", "virtual stage: run {\"iterations\"} learning iterations as a job", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    require_session(app, id);
    const Json body = parse_object(req.body);
    const std::int64_t n = require_integer(body, "iterations", "", 1, 1000);
    const storage::JobRecord job = app.jobs->submit("ilc_run", {{"session_id", id}, {"iterations", n}}, req.user).record;
    Response r = Response::json(202, dump({{"job_id", job.id}, {"status", job.status}, {"href", "/api/v1/jobs/" + std::to_string(job.id)}}));
    r.headers["Location"] = "/api/v1/jobs/" + std::to_string(job.id);
    return r;
  });

  router.post("/api/v1/ilc-sessions/{id}/stop", "stop a session (no further learning)", [&app](const Request& req) {
    const storage::IlcSessionRecord s = require_session(app, req.path_id("id"));
    if (s.status == "running") throw ApiError::conflict("a job is running this session; cancel the job first");
    if (s.status == "waiting_for_trial") app.repo.set_ilc_session_status(s.id, "stopped", "stopped on request");
    return Response::json(200, dump(session_json(app, require_session(app, s.id))));
  });
}

}  // namespace fftune::server
