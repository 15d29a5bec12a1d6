// HTML report pages: /reports/axes/{id} (the history, /reports, is history_report.cc). Data gathered here; markup in web/report.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/lti/conversions.h"
#include "server/api/api.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"
#include "web/figures/display_units.h"
#include "web/report/report_pages.h"

namespace fftune::server {
namespace {

constexpr int kTrialsPerPage = 20;

// Roots as the engineer reads them: conjugates once as a ± pair, and a root repeated to the
// shown precision once with its multiplicity ("0 (×12)": a 12-sample delay's poles).
std::string roots_text(const Eigen::VectorXcd& r) {
  if (r.size() == 0) return "none";
  std::vector<std::pair<std::string, int>> shown;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (r(i).imag() < 0) continue;  // conjugates shown once as a ± pair
    std::string s = fmt(r(i).real(), "%.6g");
    if (r(i).imag() > 0) s += " ± " + fmt(r(i).imag(), "%.6g") + "j";
    const auto same = std::find_if(shown.begin(), shown.end(), [&](const auto& e) { return e.first == s; });
    if (same == shown.end()) shown.emplace_back(std::move(s), 1);
    else ++same->second;
  }
  std::string out;
  for (const auto& [s, count] : shown) out += (out.empty() ? "" : ", ") + s + (count > 1 ? " (×" + std::to_string(count) + ")" : "");
  return out;
}

Response html_error(int status, const std::string& title, const std::string& message) {
  return Response::html(status, report::render_message(title, message));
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
             {"measurement noise σ", length_text(Json(std::vector<double>(m.simulator.noise_std.data(),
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
      const FactoredForm shown = factored_form(sys);
      const Zpk& z = shown.zpk;
      v.models.push_back({label + " zeros", roots_text(z.zeros())});
      v.models.push_back({label + " poles", roots_text(z.poles())});
      v.models.push_back({label + " gain", fmt(z.gain(), "%.8g")});
      if (!shown.verified) {
        v.models.push_back({label + " factored form",
                            "approximate: it reproduces the state-space model only to " + fmt(shown.relative_error, "%.2g") + " relative (at " +
                                fmt(shown.worst_frequency_hz, "%.4g") + " Hz); every computation uses the state space"});
      }
    } else {
      v.models.push_back({label, std::to_string(sys.states()) + " states, " + std::to_string(sys.outputs()) + " × " +
                                     std::to_string(sys.inputs()) + " (state-space form in GET /api/v1/axes/" + v.id + ")"});
    }
  };
  describe("plant", m.plant);
  describe("feedback", m.feedback);
  // How an s-domain model of the definition was discretized (absent in a stored definition: ZOH).
  if (const Json def = Json::parse(r.definition_json, nullptr, false); def.is_object()) {
    for (const char* part : {"plant", "feedback"}) {
      if (!def.contains(part) || !def[part].is_object() || def[part].value("domain", std::string("z")) != "s") continue;
      std::string how = def[part].value("discretization", std::string("zoh"));
      if (def[part].contains("prewarp_hz") && def[part]["prewarp_hz"].is_number())
        how += ", prewarped at " + fmt(def[part]["prewarp_hz"].get<double>(), "%.5g") + " Hz";
      v.models.push_back({std::string(part) + " discretization", how + " (entered in s)"});
    }
  }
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
  v.activity = axis_activity(app, id, 10);
  // The compare page of the newest controllers (up to 4) on the references the axis's newest
  // evaluations ran on (up to 2).
  const auto recent = app.repo.list_axis_evaluations(id, 200);
  std::vector<std::int64_t> evaluated_refs;
  for (auto e = recent.rbegin(); e != recent.rend() && evaluated_refs.size() < 2; ++e)
    if (std::find(evaluated_refs.begin(), evaluated_refs.end(), e->reference_id) == evaluated_refs.end()) evaluated_refs.push_back(e->reference_id);
  storage::ControllerQuery cq;
  cq.axis_id = id;
  cq.limit = 4;
  const auto newest = app.repo.list_controllers(cq);
  if (!evaluated_refs.empty() && newest.items.size() >= 2) {
    std::string cs, rs;
    for (const auto& c : newest.items) cs += (cs.empty() ? "" : ",") + std::to_string(c.id);
    for (const auto ref_id : evaluated_refs) rs += (rs.empty() ? "" : ",") + std::to_string(ref_id);
    v.compare_href = "/reports/compare?controllers=" + cs + "&references=" + rs;
  }
  if (!recent.empty()) {
    report::Figure f = figure(base, "evaluations", 1000, 450,
                              "Every evaluation of this axis's controllers in the order they ran (dots, by method) and the best "
                              "RMS error so far (line).");
    f.data_href = base + "/evaluations?format=csv";
    v.evaluations = f;
  }
  return Response::html(200, report::render_axis(v));
}

}  // namespace

void register_reports(Router& router, App& app) {
  router.get("/", "redirect to /reports", [](const Request&) {
    Response r = Response::html(302, "<a href=\"/reports\">/reports</a>");
    r.headers["Location"] = "/reports";
    return r;
  });
  router.get("/reports/axes/{id}", "an axis: models, Bode plot, evaluated error over time, sessions, jobs, controllers, trials (HTML)", [&app](const Request& req) { return axis_page(app, req); });
}

void register_report_fallbacks(Router& router) {
  const auto not_found = [](const Request& req) {
    return Response::html(404, report::render_message("Page not found", "There is no report page " + req.path + "."));
  };
  router.get("/reports/{page}", "(no such report page: HTML 404)", not_found);
  router.get("/reports/{kind}/{id}", "(no such report page: HTML 404)", not_found);
  router.get("/reports/{kind}/{id}/{more}", "(no such report page: HTML 404)", not_found);
}

}  // namespace fftune::server
