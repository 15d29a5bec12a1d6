// HTML report pages: /reports and /reports/axes/{id}. Data gathered here; markup in web/report.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/lti/conversions.h"
#include "server/api/api.h"
#include "server/http/problem.h"
#include "web/figures/display_units.h"
#include "web/report/report_pages.h"

namespace fftune::server {
namespace {

constexpr int kTrialsPerPage = 20;

std::string fmt(double x, const char* format = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

std::string with_unit(const Json& metric, const std::string& unit) {
  if (metric.is_number()) {
    const double v = metric.get<double>();
    return figures::format_with_unit(v, figures::display_unit(std::abs(v), unit));
  }
  if (metric.is_array()) {
    std::string out;
    for (const auto& m : metric) out += (out.empty() ? "" : ", ") + with_unit(m, unit);
    return out;
  }
  return "—";
}

std::string roots_text(const Eigen::VectorXcd& r) {
  if (r.size() == 0) return "none";
  std::string out;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (r(i).imag() < 0) continue;  // conjugates shown once as a ± pair
    std::string s = fmt(r(i).real(), "%.6g");
    if (r(i).imag() > 0) s += " ± " + fmt(r(i).imag(), "%.6g") + "j";
    out += (out.empty() ? "" : ", ") + s;
  }
  return out;
}

report::TrialRow trial_row(const storage::TrialRecord& t, const std::string& axis_name, const std::string& reference,
                           const std::string& unit) {
  const Json metrics = Json::parse(t.metrics_json);
  const std::string base = "/api/v1/trials/" + std::to_string(t.id);
  return {std::to_string(t.id),
          axis_name,
          "/reports/axes/" + std::to_string(t.axis_id),
          reference,
          t.source,
          std::to_string(t.length),
          with_unit(metrics.value("rms", Json()), unit),
          with_unit(metrics.value("max", Json()), unit),
          t.stamp.created_at,
          base + "/plots/error.png?width=800&height=400",
          base + "/plots/error.png?width=1600&height=800",
          base + "/signals?format=csv",
          base + "/signals"};
}

class ReferenceNames {
 public:
  explicit ReferenceNames(storage::Repository& repo) : repo_(repo) {}
  std::string operator()(const std::optional<std::int64_t>& id) {
    if (!id) return "—";
    auto it = names_.find(*id);
    if (it == names_.end()) {
      const auto r = repo_.get_reference(*id, false);
      it = names_.emplace(*id, r ? r->name : "#" + std::to_string(*id)).first;
    }
    return it->second;
  }

 private:
  storage::Repository& repo_;
  std::map<std::int64_t, std::string> names_;
};

Response html_error(int status, const std::string& title, const std::string& message) {
  return Response::html(status, report::render_message(title, message));
}

std::string crossover_text(const Json& loop) {
  std::string out;
  for (const auto& ch : loop["channels"]) {
    out += (out.empty() ? "" : ", ") + (ch["crossover_hz"].is_number() ? fmt(ch["crossover_hz"].get<double>(), "%.4g") + " Hz" : "—");
  }
  return out;
}

Response index_page(App& app) {
  report::IndexView v;
  v.version = app.version;
  v.storage = app.repo.backend();
  storage::AxisQuery aq;
  aq.limit = 200;
  const auto axes = app.repo.list_axes(aq);
  v.axes_total = std::to_string(axes.total);
  std::map<std::int64_t, std::pair<std::string, std::string>> axis_info;  // id → name, unit
  for (const auto& a : axes.items) {
    const AxisView view = app.axes.get(app.repo, a.id, app.limits);
    axis_info[a.id] = {a.name, view.model->output_unit};
    v.axes.push_back({std::to_string(a.id), a.name, a.preset.empty() ? "—" : a.preset, fmt(a.sample_time_s * 1e6, "%.4g") + " µs",
                      std::to_string(a.inputs) + " × " + std::to_string(a.outputs), a.structure, crossover_text(view.loop),
                      a.stamp.created_at, "/reports/axes/" + std::to_string(a.id)});
  }
  auto axis_name = [&](std::int64_t id) -> std::string {
    auto it = axis_info.find(id);
    return it == axis_info.end() ? "#" + std::to_string(id) : it->second.first;
  };
  storage::IlcSessionQuery sq;
  sq.limit = 10;
  const auto sessions = app.repo.list_ilc_sessions(sq);
  v.sessions_total = std::to_string(sessions.total);
  for (const auto& s : sessions.items) {
    v.sessions.push_back({std::to_string(s.id), "/reports/ilc-sessions/" + std::to_string(s.id), s.algorithm + " (" + s.stage + ")",
                          axis_name(s.axis_id), "/reports/axes/" + std::to_string(s.axis_id), s.status,
                          std::to_string(s.iteration) + " iterations", s.stamp.created_at});
  }
  storage::JobQuery jq;
  jq.limit = 10;
  const auto jobs = app.repo.list_jobs(jq);
  v.jobs_total = std::to_string(jobs.total);
  for (const auto& j : jobs.items) {
    v.jobs.push_back({std::to_string(j.id), "/reports/jobs/" + std::to_string(j.id), j.kind, j.axis_id ? axis_name(*j.axis_id) : "—",
                      j.axis_id ? "/reports/axes/" + std::to_string(*j.axis_id) : "/reports", j.status,
                      j.status == "running" ? fmt(100.0 * j.progress, "%.0f") + " %: " + j.message : j.message, j.stamp.created_at});
  }
  storage::TrialQuery tq;
  tq.limit = kTrialsPerPage;
  const auto trials = app.repo.list_trials(tq);
  v.trials_total = std::to_string(trials.total);
  ReferenceNames refs(app.repo);
  for (const auto& t : trials.items) {
    auto it = axis_info.find(t.axis_id);
    if (it == axis_info.end()) {
      const auto a = app.repo.get_axis(t.axis_id);
      it = axis_info.emplace(t.axis_id, std::make_pair(a ? a->name : "#" + std::to_string(t.axis_id), std::string("m"))).first;
    }
    v.trials.push_back(trial_row(t, it->second.first, refs(t.reference_id), it->second.second));
  }
  return Response::html(200, report::render_index(v));
}

Response axis_page(App& app, const Request& req) {
  std::int64_t id = 0;
  try {
    id = req.path_id("id");
  } catch (const ApiError&) {
    return html_error(404, "Axis not found", "There is no axis '" + req.path_params.at("id") + "'.");
  }
  int page = 1;
  if (auto p = req.query_value("page")) {
    const auto [end, ec] = std::from_chars(p->data(), p->data() + p->size(), page);
    if (ec != std::errc() || end != p->data() + p->size() || page < 1) {
      return html_error(400, "Bad page number", "The page number must be a positive integer; got '" + *p + "'.");
    }
  }
  if (!app.repo.get_axis(id)) return html_error(404, "Axis not found", "There is no axis " + std::to_string(id) + ".");
  const AxisView view = app.axes.get(app.repo, id, app.limits);
  const AxisModel& m = *view.model;
  const storage::AxisRecord& r = view.record;
  report::AxisView v;
  v.id = std::to_string(id);
  v.name = r.name;
  v.title = "Axis " + r.name;
  v.description = m.description;
  v.facts = {{"id", std::to_string(id)},
             {"preset", r.preset.empty() ? "— (explicit models)" : r.preset},
             {"sample time", fmt(r.sample_time_s * 1e6, "%.6g") + " µs (" + fmt(1.0 / r.sample_time_s, "%.6g") + " Hz)"},
             {"inputs × outputs", std::to_string(r.inputs) + " × " + std::to_string(r.outputs)},
             {"feedforward structure", r.structure},
             {"units", "input " + (m.input_unit.empty() ? std::string("—") : m.input_unit) + ", output " + m.output_unit},
             {"measurement noise σ", with_unit(Json(std::vector<double>(m.simulator.noise_std.data(),
                                                                        m.simulator.noise_std.data() + m.simulator.noise_std.size())),
                                               m.output_unit)},
             {"created", r.stamp.created_at + " by " + r.stamp.created_by}};
  const Json& loop = view.loop;
  v.loop.push_back({"closed loop", loop["closed_loop_stable"].get<bool>() ? "stable" : "UNSTABLE"});
  v.loop.push_back({"largest closed-loop pole radius", fmt(loop["closed_loop_spectral_radius"].get<double>(), "%.5f")});
  v.loop.push_back({"peak sensitivity |S|", fmt(loop["peak_sensitivity_db"].get<double>(), "%.2f") + " dB at " +
                                                fmt(loop["peak_sensitivity_hz"].get<double>(), "%.4g") + " Hz"});
  int ch = 0;
  for (const auto& c : loop["channels"]) {
    const std::string prefix = loop["channels"].size() > 1 ? "channel " + std::to_string(ch) + ": " : "";
    std::string gcs, pcs;
    for (const auto& g : c["gain_crossovers"]) {
      gcs += (gcs.empty() ? "" : "; ") + fmt(g["frequency_hz"].get<double>(), "%.5g") + " Hz (PM " +
             fmt(g["phase_margin_deg"].get<double>(), "%.1f") + "°)";
    }
    for (const auto& p : c["phase_crossovers"]) {
      pcs += (pcs.empty() ? "" : "; ") + fmt(p["frequency_hz"].get<double>(), "%.5g") + " Hz (GM " +
             fmt(p["gain_margin_db"].get<double>(), "%+.2f") + " dB)";
    }
    v.loop.push_back({prefix + "gain crossovers", gcs.empty() ? "none" : gcs});
    v.loop.push_back({prefix + "phase crossovers", pcs.empty() ? "none" : pcs});
    ++ch;
  }
  if (loop["margins_kind"] == "loop-at-a-time") v.loop.push_back({"margins", "loop at a time: loop i broken at output i, others closed"});
  auto describe = [&](const std::string& label, const StateSpace& sys) {
    if (sys.is_siso()) {
      const Zpk z = to_zpk(sys);
      v.models.push_back({label + " zeros", roots_text(z.zeros())});
      v.models.push_back({label + " poles", roots_text(z.poles())});
      v.models.push_back({label + " gain", fmt(z.gain(), "%.8g")});
    } else {
      v.models.push_back({label, std::to_string(sys.states()) + " states, " + std::to_string(sys.outputs()) + " × " +
                                     std::to_string(sys.inputs()) + " (state-space form in GET /api/v1/axes/" + v.id + ")"});
    }
  };
  describe("plant", m.plant);
  describe("feedback", m.feedback);
  const std::string base = "/api/v1/axes/" + v.id;
  v.bode_href = base + "/plots/bode.png";
  v.bode_large_href = base + "/plots/bode.png?width=1600&height=1440";
  storage::TrialQuery tq;
  tq.axis_id = id;
  tq.limit = kTrialsPerPage;
  tq.offset = (page - 1) * kTrialsPerPage;
  const auto trials = app.repo.list_trials(tq);
  v.trials_total = std::to_string(trials.total);
  ReferenceNames refs(app.repo);
  for (const auto& t : trials.items) v.trials.push_back(trial_row(t, r.name, refs(t.reference_id), m.output_unit));
  const std::int64_t pages = (trials.total + kTrialsPerPage - 1) / kTrialsPerPage;
  if (pages > 1) {
    for (std::int64_t p = 1; p <= pages && p <= 50; ++p) {
      v.pages.push_back({p == page ? "[" + std::to_string(p) + "]" : std::to_string(p), "/reports/axes/" + v.id + "?page=" + std::to_string(p)});
    }
  }
  return Response::html(200, report::render_axis(v));
}

}  // namespace

void register_reports(Router& router, App& app) {
  router.get("/reports", "the lab's tuning history (HTML)", [&app](const Request&) { return index_page(app); });
  router.get("/", "redirect to /reports", [](const Request&) {
    Response r = Response::html(302, "<a href=\"/reports\">/reports</a>");
    r.headers["Location"] = "/reports";
    return r;
  });
  router.get("/reports/axes/{id}", "an axis: models, Bode plot, trials (HTML)", [&app](const Request& req) { return axis_page(app, req); });
}

}  // namespace fftune::server
