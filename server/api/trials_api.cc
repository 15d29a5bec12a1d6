#include <random>

#include "core/common/error.h"
#include "core/stage/virtual_stage.h"
#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/io/formats.h"
#include "server/io/mat_trial.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

std::optional<storage::ReferenceRecord> load_reference(App& app, std::optional<std::int64_t> id, const std::string& field) {
  if (!id) return std::nullopt;
  auto r = app.repo.get_reference(*id, true);
  // An unknown id inside a body is the client's mistake in that field, not a missing URL.
  if (!r) throw ApiError::unprocessable("reference " + std::to_string(*id) + " does not exist", field);
  return r;
}

/// The controller a lab trial says it ran (applied.controller_id), checked before anything is
/// stored: it exists, is on this axis, and the trial names its reference.
std::optional<std::int64_t> evaluated_controller(App& app, const storage::NewTrial& trial) {
  const Json applied = Json::parse(trial.applied_json.empty() ? "{}" : trial.applied_json);
  const auto id = optional_integer(applied, "controller_id", "applied", 1, std::int64_t{1} << 62);
  if (!id) return std::nullopt;
  const auto c = app.repo.get_controller(*id);
  if (!c) throw ApiError::unprocessable("controller " + std::to_string(*id) + " does not exist", "applied.controller_id");
  if (c->axis_id != trial.axis_id) {
    throw ApiError::bad_request("controller " + std::to_string(*id) + " belongs to axis " + std::to_string(c->axis_id) + ", not this one",
                                "applied.controller_id");
  }
  if (!trial.reference_id) {
    throw ApiError::bad_request("an evaluation of controller " + std::to_string(*id) + " needs the reference the trial ran: give reference_id",
                                "reference_id");
  }
  return id;
}

/// Stores a trial; one with applied.controller_id is an evaluation of that controller as well
/// (source lab for an upload, sim for simulate), listed in GET /axes/{id}/evaluations and used by
/// compare?source=stored.
Response created_trial(App& app, storage::NewTrial trial, const std::string& created_by) {
  trial.created_by = created_by;
  const std::optional<std::int64_t> controller = evaluated_controller(app, trial);
  const storage::TrialRecord rec = app.repo.create_trial(trial);
  if (controller) {
    Json metrics = Json::parse(rec.metrics_json);
    const auto first = [](const Json& v) { return v.is_array() ? v.at(0).get<double>() : v.get<double>(); };
    const double rms = first(metrics.at("rms")), max = first(metrics.at("max"));
    metrics["source"] = trial.source;
    app.repo.add_controller_evaluation({*controller, *trial.reference_id, rec.id, std::nullopt, rms, max, dump(metrics)});
  }
  Response r = Response::json(201, dump(trial_to_json(rec)));
  r.headers["Location"] = "/api/v1/trials/" + std::to_string(rec.id);
  return r;
}

/// The query of a CSV or .mat upload: reference_id, applied (a JSON object), map (.mat only),
/// format; any other parameter is a 400 (a misspelt ?maps= must not be silently ignored).
struct UploadQuery {
  std::optional<std::int64_t> reference_id;
  Json applied = Json::object();
  MatVariableMap map;
};

UploadQuery upload_query(const Request& req, SignalFormat format) {
  UploadQuery q;
  std::vector<std::string> maps;
  for (const auto& [key, value] : req.query) {
    if (key == "map" && format == SignalFormat::kMat) {
      maps.push_back(value);
    } else if (key != "reference_id" && key != "applied" && key != "format") {
      throw ApiError::bad_request(std::string("unknown query parameter; known: reference_id, applied") +
                                      (format == SignalFormat::kMat ? ", map" : "") + ", format",
                                  key.substr(0, 64));
    }
  }
  q.reference_id = id_param(req, "reference_id");
  if (const auto applied = req.query_value("applied")) {
    try {
      q.applied = parse_object(*applied);
    } catch (const ApiError& e) {
      throw ApiError::bad_request(std::string("must be a JSON object (URL-encoded): ") + e.what(), "applied");
    }
  }
  q.map = parse_mat_map(maps);
  return q;
}

storage::TrialRecord load_trial(App& app, std::int64_t id, bool signals) {
  auto t = app.repo.get_trial(id, signals);
  if (!t) throw ApiError::not_found("trial " + std::to_string(id) + " does not exist");
  return *t;
}

}  // namespace

void register_trials_api(Router& router, App& app) {
  router.get("/api/v1/axes/{id}/trials", "the axis's trials (filters: reference_id, source)", [&app](const Request& req) {
    const std::int64_t axis_id = req.path_id("id");
    if (!app.repo.get_axis(axis_id)) throw ApiError::not_found("axis " + std::to_string(axis_id) + " does not exist");
    const auto [limit, offset] = page_params(req);
    storage::TrialQuery q;
    q.limit = limit;
    q.offset = offset;
    q.axis_id = axis_id;
    q.reference_id = id_param(req, "reference_id");
    q.source = req.query_value("source");
    if (q.source && *q.source != "sim" && *q.source != "lab") throw ApiError::bad_request("must be sim or lab", "source");
    const auto page = app.repo.list_trials(q);
    Json items = Json::array();
    for (const auto& t : page.items) items.push_back(trial_to_json(t));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.post("/api/v1/axes/{id}/trials", "upload a measured trial (JSON; CSV or MATLAB .mat with ?reference_id=, ?map=)",
              [&app](const Request& req) {
    const AxisView axis = app.axes.get(app.repo, req.path_id("id"), app.limits);
    const SignalFormat format = upload_format(req);
    if (format == SignalFormat::kCsv || format == SignalFormat::kMat) {
      const UploadQuery q = upload_query(req, format);
      const auto ref = load_reference(app, q.reference_id, "reference_id");
      const TrialContext ctx{axis.record, *axis.model, ref ? &*ref : nullptr, app.limits};
      storage::NewTrial trial = format == SignalFormat::kMat ? trial_from_mat(req.body, ctx, q.map, q.applied)
                                                             : trial_from_csv(req.body, ctx, q.applied);
      return created_trial(app, std::move(trial), req.user);
    }
    TrialUploadBody upload = read_trial_upload(req.body, app.limits);
    require_known_fields(upload.body, {"reference_id", "signals", "applied"}, "");
    const auto ref_id = optional_integer(upload.body, "reference_id", "", 1, std::int64_t{1} << 62);
    const auto ref = load_reference(app, ref_id, "reference_id");
    const TrialContext ctx{axis.record, *axis.model, ref ? &*ref : nullptr, app.limits};
    return created_trial(app, trial_from_upload(std::move(upload), ctx), req.user);
  }, BodyLimit::kSignals);

  router.post("/api/v1/axes/{id}/simulate", "run the virtual stage on a reference → a stored trial", [&app](const Request& req) {
    const AxisView axis = app.axes.get(app.repo, req.path_id("id"), app.limits);
    const Json body = parse_object(req.body);
    for (const auto& [key, _] : body.items()) {
      if (key != "reference_id" && key != "feedforward" && key != "noise_std" && key != "seed" && key != "controller_id") {
        throw ApiError::bad_request("unknown field; known: reference_id, feedforward, noise_std, seed, controller_id", key);
      }
    }
    if (body.contains("controller_id") && body.contains("feedforward")) {
      throw ApiError::bad_request("give feedforward or controller_id, not both", "controller_id");
    }
    const auto ref = load_reference(app, require_integer(body, "reference_id", "", 1, std::int64_t{1} << 62), "reference_id");
    require_reference_fits(*ref, axis.record, "reference_id");
    VirtualStageConfig config = axis.model->simulator;
    Json applied = {{"stage", "sim"}};
    if (body.contains("noise_std")) {
      const Json& n = body["noise_std"];
      const Eigen::VectorXd sigma = n.is_number() ? Eigen::VectorXd::Constant(axis.record.outputs, as_number(n, "noise_std"))
                                                  : as_vector(n, "noise_std", axis.record.outputs);
      if (sigma.size() != axis.record.outputs || (sigma.array() < 0).any()) {
        throw ApiError::bad_request("one value >= 0, or one per output", "noise_std");
      }
      config.noise_std = sigma;
      applied["noise_std"] = std::vector<double>(sigma.data(), sigma.data() + sigma.size());
    }
    const Reference reference = reference_from_record(*ref);
    Signal feedforward = Signal::zeros(0, 1, axis.record.sample_time_s);
    if (body.contains("feedforward")) {
      feedforward = Signal(as_channels(body["feedforward"], "feedforward", app.limits), axis.record.sample_time_s);
      applied["feedforward"] = "explicit";
    }
    if (body.contains("controller_id")) {
      // The controller's feedforward for this reference: a run of it on the virtual stage.
      const std::int64_t id = require_integer(body, "controller_id", "", 1, std::int64_t{1} << 62);
      const auto c = app.repo.get_controller(id);
      if (!c) throw ApiError::unprocessable("controller " + std::to_string(id) + " does not exist", "controller_id");
      if (c->axis_id != axis.record.id) throw ApiError::bad_request("controller " + std::to_string(id) + " belongs to another axis", "controller_id");
      try {
        feedforward = load_controller(app, *c).feedforward(reference);
      } catch (const InvalidArgument& e) {
        throw ApiError::bad_request(e.reason(), "controller_id");
      }
      applied["controller_id"] = id;
    }
    // A trial without a seed gets a fresh one (like a real measurement), recorded so that it
    // can be reproduced.
    std::uint64_t seed = 0;
    if (auto s = optional_integer(body, "seed", "", 0, std::int64_t{1} << 53)) {
      seed = static_cast<std::uint64_t>(*s);
    } else {
      seed = std::random_device{}() & ((std::uint64_t{1} << 53) - 1);
    }
    applied["seed"] = seed;
    VirtualStage stage(config);
    TrialSignals signals = [&] {
      try {
        return stage.run({reference.position, feedforward, seed});
      } catch (const InvalidArgument& e) {
        throw ApiError::bad_request(e.reason(), e.field());
      }
    }();
    const TrialContext ctx{axis.record, *axis.model, &*ref, app.limits};
    return created_trial(app, trial_from_simulation(signals, ctx, applied), req.user);
  }, BodyLimit::kSignals);

  router.get("/api/v1/trials/{id}", "one trial with its metrics", [&app](const Request& req) {
    return Response::json(200, dump(trial_to_json(load_trial(app, req.path_id("id"), false))));
  });

  router.get("/api/v1/trials/{id}/signals", "a trial's signals (JSON; CSV or MATLAB .mat by ?format= or Accept)", [&app](const Request& req) {
    const SignalFormat format = download_format(req);
    const storage::TrialRecord t = load_trial(app, req.path_id("id"), true);
    if (format == SignalFormat::kCsv) return Response::text(200, "text/csv", trial_signals_to_csv(t));
    if (format == SignalFormat::kMat) {
      const auto axis = app.repo.get_axis(t.axis_id);
      return mat_response(trial_to_mat(t, axis ? axis->name : ""), "trial-" + std::to_string(t.id) + ".mat");
    }
    return Response::json(200, dump(trial_signals_to_json(t)));
  });
}

}  // namespace fftune::server
