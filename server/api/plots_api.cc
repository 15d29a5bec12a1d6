#include <charconv>
#include <cmath>

#include "server/api/api.h"
#include "server/http/problem.h"
#include "server/json/trial_json.h"
#include "web/figures/bode_figure.h"
#include "web/figures/error_figure.h"
#include "web/plot/plot.h"

namespace fftune::server {
namespace {

int size_param(const Request& req, const char* name, int fallback) {
  const auto v = req.query_value(name);
  if (!v) return fallback;
  int x = 0;
  const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || end != v->data() + v->size() || x < plot::kMinFigureSizePx || x > plot::kMaxFigureSizePx) {
    throw ApiError::bad_request(std::string(name) + " must be an integer between " + std::to_string(plot::kMinFigureSizePx) +
                                    " and " + std::to_string(plot::kMaxFigureSizePx) + " pixels",
                                name);
  }
  return x;
}

Response png(const plot::Figure& figure) {
  const std::vector<unsigned char> bytes = plot::render_png(figure);
  Response r = Response::png(std::string(bytes.begin(), bytes.end()));
  r.headers["Cache-Control"] = "no-cache";
  return r;
}

std::vector<std::string> channel_names(const AxisModel& model) {
  if (model.name.empty() || model.plant.outputs() == 1) return {};
  if (model.plant.outputs() == 3) return {"X", "Y", "Z"};
  std::vector<std::string> names;
  for (int i = 0; i < model.plant.outputs(); ++i) names.push_back("channel " + std::to_string(i));
  return names;
}

}  // namespace

void register_plots_api(Router& router, App& app) {
  router.get("/api/v1/trials/{id}/plots/{name}", "a trial's plot: error.png (?width=&height=&window=)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const std::string name = req.path_params.at("name");
    if (name != "error.png") throw ApiError::not_found("trial plots: error.png");
    const auto trial = app.repo.get_trial(id, true);
    if (!trial) throw ApiError::not_found("trial " + std::to_string(id) + " does not exist");
    const Signal* e = find_signal(*trial, "e");
    if (!e) throw ApiError::not_found("trial " + std::to_string(id) + " has no error signal");
    const AxisView axis = app.axes.get(app.repo, trial->axis_id, app.limits);
    figures::ErrorFigureOptions o;
    o.width_px = size_param(req, "width", 1000);
    o.height_px = size_param(req, "height", e->channels() > 1 ? 300 * static_cast<int>(e->channels()) : 500);
    o.height_px = std::min(o.height_px, plot::kMaxFigureSizePx);
    if (auto w = req.query_value("window")) {
      int win = 0;
      const auto [end, ec] = std::from_chars(w->data(), w->data() + w->size(), win);
      if (ec != std::errc() || end != w->data() + w->size() || win < 1 || win > 100000) {
        throw ApiError::bad_request("window must be an integer number of samples between 1 and 100000", "window");
      }
      o.moving_window = win;
    }
    o.title = "Trial " + std::to_string(id) + " on " + axis.record.name + ": tracking error";
    o.output_unit = axis.model->output_unit;
    o.channel_names = channel_names(*axis.model);
    return png(figures::error_figure(*e, o));
  });

  router.get("/api/v1/axes/{id}/plots/{name}", "an axis's plot: bode.png (?width=&height=)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const std::string name = req.path_params.at("name");
    if (name != "bode.png") throw ApiError::not_found("axis plots: bode.png");
    const AxisView axis = app.axes.get(app.repo, id, app.limits);
    std::vector<double> crossovers;
    for (const auto& ch : axis.loop["channels"]) {
      if (ch["crossover_hz"].is_number()) crossovers.push_back(ch["crossover_hz"].get<double>());
    }
    figures::BodeFigureOptions o;
    o.width_px = size_param(req, "width", 1000);
    o.height_px = size_param(req, "height", 900);
    o.title = axis.record.name + ": plant, controller and loop";
    return png(figures::bode_figure(*axis.model, crossovers, o));
  });
}

}  // namespace fftune::server
