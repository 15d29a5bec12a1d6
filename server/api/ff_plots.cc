#include <charconv>
#include <cmath>
#include <cstdlib>

#include "server/api/api.h"
#include "server/api/job_view_parts.h"
#include "server/api/plot_support.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"
#include "server/json/controller_json.h"
#include "web/figures/ff_figures.h"

namespace fftune::server {

MovingWindow moving_window(const Request& req) {
  const auto seconds = req.query_value("window_s");
  const auto samples = req.query_value("window");
  if (seconds && samples) throw ApiError::bad_request("give window_s (seconds) or window (samples), not both", "window");
  MovingWindow w;
  if (samples) {
    int n = 0;
    const auto [end, ec] = std::from_chars(samples->data(), samples->data() + samples->size(), n);
    if (ec != std::errc() || end != samples->data() + samples->size() || n < 1 || n > 100000) {
      throw ApiError::bad_request("window must be an integer number of samples from 1 to 100000 (or give window_s in seconds); got '" +
                                      samples->substr(0, 40) + "'",
                                  "window");
    }
    w.samples = n;
  } else if (seconds) {
    const char* begin = seconds->c_str();
    char* end = nullptr;
    w.seconds = std::strtod(begin, &end);
    if (end == begin || *end != '\0' || !(w.seconds > 0.0 && w.seconds <= 100.0)) {
      throw ApiError::bad_request("window_s must be a duration in seconds, > 0 and ≤ 100", "window_s");
    }
  }
  return w;
}

int MovingWindow::at(double sample_time_s) const {
  if (samples) return *samples;
  const double n = std::round(seconds / sample_time_s);
  if (n > 100000) throw ApiError::bad_request("window_s spans more than 100000 samples at this sample time", "window_s");
  return std::max(1, static_cast<int>(n));
}

int moving_window_samples(const Request& req, double sample_time_s) { return moving_window(req).at(sample_time_s); }

int size_param(const Request& req, const char* name, int fallback) {
  const auto v = req.query_value(name);
  if (!v) return fallback;
  int x = 0;
  const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || end != v->data() + v->size() || x < plot::kMinFigureSizePx || x > plot::kMaxFigureSizePx) {
    throw ApiError::bad_request(std::string(name) + " must be an integer between " + std::to_string(plot::kMinFigureSizePx) + " and " +
                                    std::to_string(plot::kMaxFigureSizePx) + " pixels",
                                name);
  }
  return x;
}

figures::FigureSize size_of(const Request& req, int w, int h) { return {size_param(req, "width", w), size_param(req, "height", h)}; }

Response figure_response(const Request& req, const plot::Figure& figure) {
  if (req.accepts("text/csv")) return Response::text(200, "text/csv", plot::figure_csv(figure));
  const std::vector<unsigned char> bytes = plot::render_png(figure);
  Response r = Response::png(std::string(bytes.begin(), bytes.end()));
  r.headers["Cache-Control"] = "no-cache";
  return r;
}

namespace {

/// Log-spaced frequencies from 0.1 Hz (or 1e-3 of Nyquist) to just below Nyquist.
Eigen::VectorXd bode_grid(double T, int points) {
  const double nyq = 0.5 / T;
  const double lo = std::min(0.1, 1e-3 * nyq);
  Eigen::VectorXd f(points);
  for (int i = 0; i < points; ++i) f(i) = lo * std::pow(0.999 * nyq / lo, static_cast<double>(i) / (points - 1));
  return f;
}

std::vector<figures::ResponseCurve> controller_curves(App& app, const std::vector<std::int64_t>& ids, const Eigen::VectorXd& f) {
  std::vector<figures::ResponseCurve> curves;
  for (std::int64_t id : ids) {
    const auto c = app.repo.get_controller(id);
    if (!c || c->kind == "ilc_signal") continue;
    const FeedforwardController ff = load_controller(app, *c);
    curves.push_back({c->kind + " (controller " + std::to_string(id) + ")", c->kind == "iv_basis" ? "iv" : c->kind, ff.frequency_response(f)});
  }
  return curves;
}

}  // namespace

namespace job_parts {

Response basis_fit_plot(const JobView& j, const Request& req) {
  return figure_response(req, figures::basis_fit_figure(j.signal("ilc_signal"), j.signal("basis_fit"), j.input_unit("target unit"),
                                                        j.title() + ": acc/jerk/snap fit to the ILC signal", size_of(req, 1000, 650)));
}

Response deltaf_per_d_plot(const JobView& j, const Request& req, const Json& s) {
  std::vector<figures::DeltaFPerD> rows;
  for (std::size_t i = 0; i < s.at("per_d").size(); ++i) {
    const Json& b = s["per_d"][i];
    const Json& e = s["min_equation_error_per_d"][i];
    rows.push_back({b.at("d"), b.at("m"), b.at("n"), b.at("fit_error").is_number() ? b["fit_error"].get<double>() : std::nan(""),
                    e.at("equation_error")});
  }
  const int best = s.at("best").is_object() ? s["best"]["d"].get<int>() : -1;
  return figure_response(req, figures::deltaf_per_d_figure(rows, s.at("target_rms"), best, j.input_unit("target unit"),
                                                           j.title() + ": ΔF fit error against d (seed 000 Fig. 8a)", size_of(req, 1000, 550)));
}

Response deltaf_fit_plot(const JobView& j, const Request& req, const std::string& target_signal) {
  return figure_response(req, figures::deltaf_fit_figure(j.signal(target_signal), j.signal("deltaf_output"), j.input_unit("target unit"),
                                                         j.title() + ": ΔF output against the residual ILC signal (Fig. 8b)", size_of(req, 1000, 650)));
}

Response stage_errors_plot(const JobView& j, const Request& req, bool spectrum) {
  const AxisView& axis = j.require_axis(spectrum ? "spectrum.png" : "errors.png");
  // ?reference=i: the i-th of the job's reference_ids (0: the training reference).
  const Json& ids = j.result.at("reference_ids");
  const std::string given = req.query_value("reference").value_or("0");
  int index = -1;
  const auto [end, ec] = std::from_chars(given.data(), given.data() + given.size(), index);
  if (ec != std::errc() || end != given.data() + given.size() || index < 0 || index >= static_cast<int>(ids.size()))
    throw ApiError::bad_request("must be an index 0 … " + std::to_string(ids.size() - 1) + " into the job's reference_ids", "reference");
  const std::int64_t reference_id = ids.at(static_cast<std::size_t>(index));
  std::vector<figures::Curve> curves;
  for (const auto& st : j.result.at("stages")) {
    if (st.at("reference_id") != reference_id) continue;
    const std::string n = st.at("name");
    if (auto e = j.app.repo.get_job_signal(j.job.id, "error_" + n + "_" + std::to_string(index))) curves.push_back({stage_label(n, false), n, *e});
  }
  if (curves.empty()) throw ApiError::not_found("no errors for reference index " + std::to_string(index));
  const std::string which = reference_label(j.app.repo, reference_id) + (index == 0 ? ", training" : "");
  const std::string out = axis.model->output_unit;
  if (spectrum)
    return figure_response(req, figures::cumulative_spectrum_figure(curves, out, j.title() + ": cumulative power spectrum of the error, " + which,
                                                                    size_of(req, 1000, 550)));
  return figure_response(req, figures::stage_errors_figure(curves, out, moving_window_samples(req, axis.record.sample_time_s),
                                                           j.title() + ": tracking error per stage, " + which,
                                                           size_of(req, 1000, 260 * static_cast<int>(curves.size()))));
}

Response bode_plot(const JobView& j, const Request& req) {
  const AxisView& axis = j.require_axis("bode.png");
  std::vector<std::int64_t> ids;
  std::string what;
  if (j.result.contains("controller_ids") && j.result["controller_ids"].is_object()) {
    for (const auto& [k, v] : j.result["controller_ids"].items()) ids.push_back(v.get<std::int64_t>());
    what = "feedforward controllers";
  } else if (j.result.contains("controller_id")) {
    ids.push_back(j.result["controller_id"].get<std::int64_t>());
    what = "tuned controller";
  } else {
    throw ApiError::not_found("job " + std::to_string(j.job.id) + " stored no controller: it has no bode.png");
  }
  const Eigen::VectorXd f = bode_grid(axis.record.sample_time_s, 600);
  return figure_response(req, figures::feedforward_bode_figure(axis.model->plant, f, controller_curves(j.app, ids, f), axis.model->input_unit,
                                                               axis.model->output_unit, j.title() + ": " + what + " against the plant inverse",
                                                               size_of(req, 1000, 800)));
}

namespace {

/// Where the reference changes between consecutive rows (the iterations figure's dotted lines).
std::vector<int> reference_changes(const Json& rows) {
  std::vector<int> changes;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i].at("reference_id") != rows[i - 1].at("reference_id")) changes.push_back(static_cast<int>(i));
  return changes;
}

Response iterations_response(const JobView& j, const Request& req, const std::vector<figures::MethodHistory>& methods, const Json& rows) {
  const AxisView& axis = j.require_axis("iterations.png");
  return figure_response(req, figures::iterations_figure(methods, reference_changes(rows), axis.model->output_unit,
                                                         j.title() + ": RMS and max error per iteration", size_of(req, 1000, 700)));
}

}  // namespace

Response history_plot(const JobView& j, const Request& req, const std::string& method) {
  const Json& rows = j.result.at("history");
  figures::MethodHistory h{method, {}, {}};
  for (const auto& r : rows) {
    h.rms.push_back(r.at("rms"));
    h.max_abs.push_back(r.at("max"));
  }
  return iterations_response(j, req, {h}, rows);
}

Response compare_iterations_plot(const JobView& j, const Request& req) {
  const Json& rows = j.result.at("iterations");
  std::vector<figures::MethodHistory> methods;
  for (const auto& m : j.result.at("methods")) {
    figures::MethodHistory h{m.get<std::string>(), {}, {}};
    for (const auto& r : rows) {
      h.rms.push_back(r.at("rms").at(h.method));
      h.max_abs.push_back(r.at("max").at(h.method));
    }
    methods.push_back(std::move(h));
  }
  return iterations_response(j, req, methods, rows);
}

Response stored_errors_plot(const JobView& j, const Request& req, bool per_method, const std::string& final_method) {
  const AxisView& axis = j.require_axis("errors.png");
  std::vector<figures::Curve> curves;
  for (const std::string& n : j.app.repo.list_job_signal_names(j.job.id)) {
    if (n.rfind("error_", 0) == 0) curves.push_back({n.substr(6), per_method ? n.substr(6) : "basis", j.signal(n)});
    if (n == "final_error") curves.push_back({"final", final_method, j.signal(n)});
  }
  if (curves.empty()) throw ApiError::not_found("the job stored no errors");
  const std::string out = axis.model->output_unit;
  if (req.query_value("spectrum"))
    return figure_response(req, figures::cumulative_spectrum_figure(curves, out, j.title() + ": cumulative power spectrum of the last errors",
                                                                    size_of(req, 1000, 550)));
  return figure_response(req, figures::stage_errors_figure(curves, out, moving_window_samples(req, axis.record.sample_time_s), j.title() + ": tracking errors",
                                                           size_of(req, 1000, std::min(4000, 240 * static_cast<int>(curves.size())))));
}

}  // namespace job_parts

void register_controller_plots(Router& router, App& app) {
  router.get("/api/v1/tuning-sessions/{id}/plots/{name}", "a tuning session's plot: iterations.png (RMS and max per task)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    if (req.path_params.at("name") != "iterations.png") throw ApiError::not_found("tuning session plots: iterations.png");
    const auto s = app.repo.get_tuning_session(id);
    if (!s) throw ApiError::not_found("tuning session " + std::to_string(id) + " does not exist");
    const auto tasks = app.repo.list_tuning_tasks(id);
    if (tasks.empty()) throw ApiError::not_found("the session has no task yet");
    figures::MethodHistory h{s->method, {}, {}};
    std::vector<int> changes;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const Json m = Json::parse(tasks[i].metrics_json);
      h.rms.push_back(m.at("rms"));
      h.max_abs.push_back(m.at("max"));
      if (i > 0 && tasks[i].reference_id != tasks[i - 1].reference_id) changes.push_back(static_cast<int>(i));
    }
    const AxisView axis = app.axes.get(app.repo, s->axis_id, app.limits);
    return figure_response(req, figures::iterations_figure({h}, changes, axis.model->output_unit,
                                          "Tuning session " + std::to_string(id) + " (" + s->method + ") on " + axis.record.name + ": error per task",
                                          size_of(req, 1000, 700)));
  });
  router.get("/api/v1/controllers/{id}/plots/{name}", "a controller's plot: bode.png (against the plant inverse)", [&app](const Request& req) {
    const std::int64_t id = req.path_id("id");
    const std::string name = req.path_params.at("name");
    const auto c = app.repo.get_controller(id);
    if (!c) throw ApiError::not_found("controller " + std::to_string(id) + " does not exist");
    if (name != "bode.png") throw ApiError::not_found("controller plots: bode.png");
    if (c->kind == "ilc_signal") throw ApiError::not_found("an ILC signal has no frequency response");
    const AxisView axis = app.axes.get(app.repo, c->axis_id, app.limits);
    const Eigen::VectorXd f = bode_grid(axis.record.sample_time_s, 600);
    return figure_response(req, figures::feedforward_bode_figure(axis.model->plant, f, controller_curves(app, {id}, f), axis.model->input_unit,
                                                axis.model->output_unit, "Controller " + std::to_string(id) + " (" + c->kind + ") on " + axis.record.name,
                                                size_of(req, 1000, 800)));
  });
}

}  // namespace fftune::server
