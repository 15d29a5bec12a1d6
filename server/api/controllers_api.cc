#include <algorithm>

#include "core/common/error.h"
#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/io/controller_export.h"
#include "server/io/formats.h"
#include "server/json/controller_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server {

namespace {

storage::ControllerRecord require_controller(App& app, std::int64_t id) {
  const auto c = app.repo.get_controller(id);
  if (!c) throw ApiError::not_found("controller " + std::to_string(id) + " does not exist");
  return *c;
}

storage::ControllerOrder order_param(const Request& req) {
  const auto s = req.query_value("sort");
  if (!s || *s == "newest") return storage::ControllerOrder::kNewest;
  if (*s == "fit_error") return storage::ControllerOrder::kFitError;
  if (*s == "evaluated_rms" || *s == "evaluated_error") return storage::ControllerOrder::kEvaluatedRms;
  throw ApiError::bad_request("expected newest, fit_error or evaluated_rms, got '" + *s + "'", "sort");
}

// GET /controllers/{id}: the record with its evaluations.
Json controller_json(App& app, const storage::ControllerRecord& c) {
  Json j = controller_to_json(c);
  Json evaluations = Json::array();
  for (const auto& e : app.repo.list_controller_evaluations(c.id)) {
    evaluations.push_back({{"reference_id", e.reference_id}, {"trial_id", e.trial_id ? Json(*e.trial_id) : Json(nullptr)},
                           {"job_id", e.job_id ? Json(*e.job_id) : Json(nullptr)}, {"rms", e.rms}, {"max", e.max_abs},
                           {"created_at", e.created_at}});
  }
  j["evaluations"] = evaluations;
  return j;
}

}  // namespace

void register_controllers_api(Router& router, App& app) {
  router.get("/api/v1/controllers/{id}", "a candidate feedforward controller with its definition, provenance and evaluations",
             [&app](const Request& req) {
               const storage::ControllerRecord c = require_controller(app, req.path_id("id"));
               // It used to answer JSON to ?format=mat as well: a file in another format is the export's.
               if (const auto format = req.query_value("format"); format && *format != "json")
                 throw ApiError::bad_request("this answers JSON only; the controller as C or .mat is GET /api/v1/controllers/" +
                                                 std::to_string(c.id) + "/export?format=c|mat|json",
                                             "format");
               return Response::json(200, dump(controller_json(app, c)));
             });

  router.get("/api/v1/controllers/{id}/export",
             "the controller for a real-time target: ?format=c (a C99 streaming filter), mat (MATLAB/Octave), json (definition + "
             "streaming form)",
             [&app](const Request& req) {
               const storage::ControllerRecord c = require_controller(app, req.path_id("id"));
               const auto format = req.query_value("format");
               if (!format) throw ApiError::bad_request("give ?format=c (C99 source), mat (MATLAB .mat) or json", "format");
               if (*format != "c" && *format != "mat" && *format != "json")
                 throw ApiError::bad_request("format must be c, mat or json, got '" + format->substr(0, 40) + "'", "format");
               const FeedforwardController controller = load_controller(app, c);
               const AxisView axis = app.axes.get(app.repo, c.axis_id, app.limits);
               io::ExportInfo info;
               info.controller_id = c.id;
               info.name = c.name;
               info.axis_name = axis.record.name;
               info.input_unit = axis.model->input_unit;
               info.output_unit = axis.model->output_unit;
               info.generator = "fftuned " + app.version;
               try {
                 if (*format == "c") {
                   Response r = Response::text(200, "text/x-csrc; charset=us-ascii", io::controller_c_source(controller, info));
                   r.headers["Content-Disposition"] = "attachment; filename=\"fftune_ff_" + std::to_string(c.id) + ".c\"";
                   return r;
                 }
                 if (*format == "mat") return mat_response(io::controller_mat_file(controller, info), "controller_" + std::to_string(c.id) + ".mat");
                 Json j = controller_json(app, c);
                 j["streaming"] = io::streaming_form_json(controller, info);
                 return Response::json(200, dump(j));
               } catch (const io::ExportRefused& e) {
                 throw ApiError::unprocessable("controller " + std::to_string(c.id) + " (" + c.kind + ") cannot be exported as C: " + e.what(),
                                               "format");
               }
             });

  router.get("/api/v1/axes/{id}/controllers", "an axis's controllers (?sort=newest|fit_error|evaluated_rms, ?kind=)", [&app](const Request& req) {
    const std::int64_t axis = req.path_id("id");
    if (!app.repo.get_axis(axis)) throw ApiError::not_found("axis " + std::to_string(axis) + " does not exist");
    const auto [limit, offset] = page_params(req);
    storage::ControllerQuery q;
    q.limit = limit;
    q.offset = offset;
    q.axis_id = axis;
    q.kind = req.query_value("kind");
    if (q.kind) {
      static const std::vector<std::string> kinds{"basis", "iv_basis", "basis+deltaf", "mdi", "zpetc", "zmetc", "nmpzitc", "ilc_signal"};
      if (std::find(kinds.begin(), kinds.end(), *q.kind) == kinds.end())
        throw ApiError::bad_request("unknown kind '" + *q.kind + "'; known: basis, iv_basis, basis+deltaf, mdi, zpetc, zmetc, nmpzitc, ilc_signal", "kind");
    }
    q.order = order_param(req);
    const auto page = app.repo.list_controllers(q);
    Json items = Json::array();
    for (const auto& c : page.items) items.push_back(controller_to_json(c));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.post("/api/v1/controllers/{id}/feedforward",
              "u_ff of the controller for a reference {\"reference_id\"} (JSON, or CSV by Accept: text/csv)", [&app](const Request& req) {
                const storage::ControllerRecord c = require_controller(app, req.path_id("id"));
                const Json body = parse_object(req.body);
                const std::int64_t ref_id = require_integer(body, "reference_id", "", 1, std::int64_t{1} << 62);
                const auto r = app.repo.get_reference(ref_id, true);
                if (!r) throw ApiError::unprocessable("reference " + std::to_string(ref_id) + " does not exist", "reference_id");
                const FeedforwardController controller = load_controller(app, c);
                const Reference ref = reference_from_record(*r);
                Signal u = Signal::zeros(0, 1, 1.0);
                try {
                  u = controller.feedforward(ref);
                } catch (const InvalidArgument& e) {
                  throw ApiError::bad_request(e.reason(), "reference_id");
                }
                if (req.accepts("text/csv")) return Response::text(200, "text/csv", feedforward_csv(u));
                return Response::json(200, dump({{"controller_id", c.id}, {"reference_id", ref_id}, {"sample_time", u.sample_time_s()},
                                                 {"length", u.length()}, {"u_ff", channels_to_json(u.samples())}}));
              }, BodyLimit::kSignals);
}

}  // namespace fftune::server
