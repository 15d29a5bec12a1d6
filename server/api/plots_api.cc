#include <charconv>
#include <cmath>

#include "server/api/api.h"
#include "server/api/evaluations.h"
#include "server/api/plot_support.h"
#include "server/http/problem.h"
#include "server/json/trial_json.h"
#include "web/figures/bode_figure.h"
#include "web/figures/error_figure.h"
#include "web/figures/ilc_figures.h"
#include "server/app/ilc_service.h"
#include "server/json/reference_json.h"
#include "web/plot/plot.h"

namespace fftune::server {
namespace {

std::vector<std::string> channel_names(const AxisModel& model) {
  if (model.name.empty() || model.plant.outputs() == 1) return {};
  if (model.plant.outputs() == 3) return {"X", "Y", "Z"};
  std::vector<std::string> names;
  for (int i = 0; i < model.plant.outputs(); ++i) names.push_back("channel " + std::to_string(i));
  return names;
}

Signal output_of(const storage::TrialRecord& t) {
  const Signal* y = find_signal(t, "y");
  return y ? *y : Signal::zeros(t.length, 1, t.sample_time_s);
}

Signal error_of(const storage::TrialRecord& t) {
  const Signal* e = find_signal(t, "e");
  return e ? *e : Signal::zeros(t.length, 1, t.sample_time_s);
}

Response session_plot(App& app, const Request& req) {
  const std::int64_t id = req.path_id("id");
  const std::string name = req.path_params.at("name");
  const StoredSession s = stored_session(app, id);
  const auto& iterations = s.iterations;
  const std::string title = "ILC session " + std::to_string(id) + " on " + s.axis.record.name;
  const std::string unit = s.axis.model->output_unit;
  if (name == "convergence.png") {
    return figure_response(req, figures::convergence_figure(history_of(s), unit, title + ": convergence", size_of(req, 1000, 500)));
  }
  if (name == "feedforward.png") {
    return figure_response(req, figures::feedforward_figure(s.learned, s.axis.model->input_unit,
                                           title + ": learned feedforward, iteration " + std::to_string(s.record.iteration),
                                           size_of(req, 1000, 300 * std::max(1, static_cast<int>(s.learned.channels())))));
  }
  if (name == "errors.png" || name == "contour.png") {
    if (iterations.empty()) throw ApiError::not_found("the session has no trial yet");
    const auto first = app.repo.get_trial(iterations.front().trial_id, true);
    const auto last = app.repo.get_trial(iterations.back().trial_id, true);
    if (!first || !last) throw ApiError::not_found("the session's trials were deleted");
    const std::string first_label = "iteration " + std::to_string(iterations.front().iteration);
    const std::string last_label = "iteration " + std::to_string(iterations.back().iteration);
    if (name == "errors.png") {
      return figure_response(req, figures::compare_errors_figure({{first_label, "feedback", error_of(*first)}, {last_label, "ilc", error_of(*last)}}, unit,
                                                title + ": first and last iteration", size_of(req, 1000, 300 * s.axis.record.outputs)));
    }
    if (s.axis.record.outputs < 2) throw ApiError::not_found("contour.png needs an axis with two or more outputs");
    const auto reference = app.repo.get_reference(s.record.reference_id, true);
    if (!reference) throw ApiError::not_found("reference " + std::to_string(s.record.reference_id) + " of the session is gone");
    const Reference ref = reference_from_record(*reference);
    return figure_response(req, figures::contour_figure(Signal(Eigen::MatrixXd(ref.position.samples().leftCols(2)), ref.sample_time_s()),
                                       {{first_label, "feedback", output_of(*first)}, {last_label, "ilc", output_of(*last)}},
                                       title + ": X–Y contour", size_of(req, 900, 1100)));
  }
  throw ApiError::not_found("session plots: convergence.png, errors.png, feedforward.png, contour.png");
}

}  // namespace

void register_plots_api(Router& router, App& app) {
  router.get("/api/v1/ilc-sessions/{id}/plots/{name}", "a session's plot: convergence, errors, feedforward, contour (.png)",
             [&app](const Request& req) { return session_plot(app, req); });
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
    o.moving_window = moving_window_samples(req, axis.record.sample_time_s);
    o.title = "Trial " + std::to_string(id) + " on " + axis.record.name + ": tracking error";
    o.output_unit = axis.model->output_unit;
    o.channel_names = channel_names(*axis.model);
    return figure_response(req, figures::error_figure(*e, o));
  });

  router.get("/api/v1/axes/{id}/plots/{name}", "an axis's plot: bode.png, evaluations.png (?width=&height=)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const std::string name = req.path_params.at("name");
    if (name != "bode.png" && name != "evaluations.png") throw ApiError::not_found("axis plots: bode.png, evaluations.png");
    const AxisView axis = app.axes.get(app.repo, id, app.limits);
    if (name == "evaluations.png") return evaluations_plot(app, req, axis);
    std::vector<double> crossovers;
    for (const auto& ch : axis.loop["channels"]) {
      if (ch["crossover_hz"].is_number()) crossovers.push_back(ch["crossover_hz"].get<double>());
    }
    figures::BodeFigureOptions o;
    o.width_px = size_param(req, "width", 1000);
    o.height_px = size_param(req, "height", 900);
    o.title = axis.record.name + ": plant, controller and loop";
    return figure_response(req, figures::bode_figure(*axis.model, crossovers, o));
  });
}

}  // namespace fftune::server
