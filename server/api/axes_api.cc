#include "core/common/error.h"
#include "core/presets/presets.h"
#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/json/axis_json.h"
#include "server/json/model_json.h"

namespace fftune::server {
namespace {

/// The display part of an axis (description, its models in factored form, the simulator): the
/// costly part of the answer, computed from the model alone. A factored form that does not
/// reproduce the model is shown with its error (model_to_json); only a failure to compute one
/// at all is a 422 naming the model (its definition's field).
Json axis_models_json(const AxisModel& model) {
  const auto shown = [](const StateSpace& sys, const char* field) {
    try {
      return model_to_json(sys);
    } catch (const NumericalFailure& e) {
      throw ApiError::unprocessable(std::string("numerical failure: ") + e.what(), field);
    }
  };
  const auto& sigma = model.simulator.noise_std;
  return {{"description", model.description},
          {"models",
           {{"plant", shown(model.plant, "plant")},
            {"feedback", shown(model.feedback, "feedback")},
            {"simulator_plant", shown(model.simulator.plant, "simulator.plant")}}},
          {"simulator",
           {{"noise_std", std::vector<double>(sigma.data(), sigma.data() + sigma.size())},
            {"seed", model.simulator.seed},
            {"true_plant_differs", !(model.simulator.plant.A() == model.plant.A() && model.simulator.plant.C() == model.plant.C())}}}};
}

/// An axis as the API shows it: its record and loop summary, with `models` (axis_models_json)
/// merged in when given.
Json axis_json(const AxisView& view, const Json* models = nullptr) {
  const storage::AxisRecord& r = view.record;
  Json j = {{"id", r.id},
            {"name", r.name},
            {"preset", r.preset.empty() ? Json(nullptr) : Json(r.preset)},
            {"sample_time", r.sample_time_s},
            {"inputs", r.inputs},
            {"outputs", r.outputs},
            {"structure", r.structure},
            {"units", {{"input", view.model->input_unit}, {"output", view.model->output_unit}}},
            {"definition", Json::parse(r.definition_json)},
            {"loop", view.loop},
            {"plots", {"bode"}},
            {"created_at", r.stamp.created_at},
            {"created_by", r.stamp.created_by},
            {"updated_at", r.updated_at}};
  if (models) j.update(*models);
  return j;
}

/// axis_json with the models.
Json full_axis_json(const AxisView& view) {
  const Json models = axis_models_json(*view.model);
  return axis_json(view, &models);
}

}  // namespace

void register_axes_api(Router& router, App& app) {
  router.get("/api/v1/presets", "the axis presets that ship with fftune", [](const Request&) {
    Json items = Json::array();
    for (const auto& name : preset_names()) {
      const AxisModel m = make_preset(name);
      items.push_back({{"name", name},
                       {"description", m.description},
                       {"sample_time", m.sample_time_s},
                       {"inputs", m.plant.inputs()},
                       {"outputs", m.plant.outputs()}});
    }
    return Response::json(200, dump({{"items", items}, {"total", items.size()}}));
  });

  router.post("/api/v1/axes", "create an axis from a preset or explicit models", [&app](const Request& req) {
    const Json body = parse_object(req.body);
    NewAxisFromJson parsed = new_axis_from_json(body, app.limits);
    parsed.axis.created_by = req.user;
    // The costly part of the answer (display models, loop analysis) is computed before anything is
    // stored: a model that parses but cannot be shown is refused with nothing written.
    storage::AxisRecord draft;
    draft.name = parsed.axis.name;
    draft.definition_json = parsed.axis.definition_json;
    AxisView view = view_of(std::move(draft), std::make_shared<const AxisModel>(std::move(parsed.model)));
    const Json models = axis_models_json(*view.model);
    view.record = app.repo.create_axis(parsed.axis);
    app.axes.put(view);
    Response r = Response::json(201, dump(axis_json(view, &models)));
    r.headers["Location"] = "/api/v1/axes/" + std::to_string(view.record.id);
    return r;
  }, BodyLimit::kSignals);

  router.get("/api/v1/axes", "list axes (filters: name, preset)", [&app](const Request& req) {
    const auto [limit, offset] = page_params(req);
    storage::AxisQuery q;
    q.limit = limit;
    q.offset = offset;
    q.name = req.query_value("name");
    q.preset = req.query_value("preset");
    const auto page = app.repo.list_axes(q);
    Json items = Json::array();
    for (const auto& rec : page.items) items.push_back(axis_json(app.axes.get(app.repo, rec.id, app.limits)));
    return Response::json(200, dump(page_json(items, page.total, limit, offset)));
  });

  router.get("/api/v1/axes/{id}", "one axis with its models and loop analysis", [&app](const Request& req) {
    return Response::json(200, dump(full_axis_json(app.axes.get(app.repo, req.path_id("id"), app.limits))));
  });

  router.patch("/api/v1/axes/{id}", "rename or change an axis (JSON merge patch of its definition)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const Json patch = parse_object(req.body);
    const auto current = app.repo.get_axis(id);
    if (!current) throw ApiError::not_found("axis " + std::to_string(id) + " does not exist");
    const AxisUpdateFromJson parsed = axis_update_from_json(*current, patch, app.limits);
    // As for a create, the costly part of the answer is computed from the patched model before the
    // change is stored; the answer itself is read back (another PATCH may land in between).
    loop_summary(parsed.model);
    axis_models_json(parsed.model);
    if (!app.repo.update_axis(id, parsed.update)) throw ApiError::not_found("axis " + std::to_string(id) + " does not exist");
    app.axes.forget(id);
    return Response::json(200, dump(full_axis_json(app.axes.get(app.repo, id, app.limits))));
  }, BodyLimit::kSignals);

  router.del("/api/v1/axes/{id}", "delete an axis (?cascade=true also deletes its trials)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const auto cascade = req.query_value("cascade");
    if (cascade && *cascade != "true" && *cascade != "false") throw ApiError::bad_request("must be true or false", "cascade");
    switch (app.repo.delete_axis(id, cascade && *cascade == "true")) {
      case storage::DeleteOutcome::kDeleted:
        app.axes.forget(id);
        return Response::text(204, "text/plain", "");
      case storage::DeleteOutcome::kNotFound:
        throw ApiError::not_found("axis " + std::to_string(id) + " does not exist");
      case storage::DeleteOutcome::kHasDependents:
        throw ApiError::conflict("axis " + std::to_string(id) + " has trials; delete with ?cascade=true to remove them too");
    }
    throw ApiError::conflict("unexpected delete outcome");
  });
}

}  // namespace fftune::server
