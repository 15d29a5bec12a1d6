// HTML report pages of ILC sessions and jobs (/reports/ilc-sessions/{id}, /reports/jobs/{id}).
#include <cmath>
#include <cstdio>

#include "server/api/api.h"
#include "server/api/job_view_parts.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"
#include "web/figures/display_units.h"
#include "web/report/report_pages.h"

namespace fftune::server {
namespace {

// A session's normalized "q" (server/json/ilc_json.h) in words.
std::string q_description(const Json& q) {
  const std::string type = q.value("type", "none");
  const auto hz = [](const Json& v) { return fmt(v.get<double>(), "%.4g") + " Hz"; };
  const std::string support = q.contains("support") ? ", support ±" + std::to_string(q["support"].get<int>()) + " samples" : "";
  if (type == "none") return "none (Q = 1)";
  if (type == "gaussian") return "zero-phase Gaussian, " + hz(q.at("bandwidth_hz")) + support;
  if (type == "butterworth")
    return "zero-phase Butterworth |H|², order " + std::to_string(q.at("order").get<int>()) + ", " + hz(q.at("bandwidth_hz")) + support;
  if (type == "gaussian_ltv") {
    const std::size_t n = q.contains("segments") ? q["segments"].size() : 0;
    return "time-varying zero-phase Gaussian, base " + hz(q.at("beta_hz")) + ", " + std::to_string(n) + " segment" + (n == 1 ? "" : "s") +
           ", smoothed over " + std::to_string(q.value("smoothing_samples", 0)) + " samples" + support;
  }
  return type;
}

Response session_page(App& app, const Request& req) {
  std::int64_t id = 0;
  try {
    id = req.path_id("id");
  } catch (const ApiError&) {
    return Response::html(404, report::render_message("ILC session not found", "There is no ILC session '" + req.path_params.at("id") + "'."));
  }
  const auto s = app.repo.get_ilc_session(id);
  if (!s) return Response::html(404, report::render_message("ILC session not found", "There is no ILC session " + std::to_string(id) + "."));
  const auto axis = app.repo.get_axis(s->axis_id);
  const auto ref = app.repo.get_reference(s->reference_id, false);
  const std::string unit = axis_unit(app, s->axis_id);
  const std::string unit_in = axis_input_unit(app, s->axis_id);
  const Json p = Json::parse(s->settings_json);
  report::DocumentView v;
  v.title = "ILC session " + std::to_string(id);
  v.subtitle = (axis ? axis->name : "?") + " · " + (ref ? ref->name : "?") + " · " + s->algorithm + " on the " +
               (s->stage == "sim" ? "virtual stage" : "lab stage");
  v.refresh_seconds = s->status == "running" ? 2 : 0;
  v.facts = {{"status", s->status + (s->status_reason.empty() ? "" : " — " + s->status_reason)},
             {"iteration", std::to_string(s->iteration) + " of at most " + std::to_string(p.value("max_iterations", 0))},
             {"algorithm", s->algorithm},
             {"learning gain γ", fmt(p.value("gamma", 1.0))},
             {"Q-filter", q_description(p["q"])},
             {"u_limit", p["u_limit"].is_null() ? std::string("none") : fmt(p["u_limit"].get<double>())},
             {"created", s->stamp.created_at + " by " + s->stamp.created_by}};
  v.links = {{"axis " + std::to_string(s->axis_id), "/reports/axes/" + std::to_string(s->axis_id)},
             {"session (JSON)", "/api/v1/ilc-sessions/" + std::to_string(id)},
             {"next feedforward (CSV)", "/api/v1/ilc-sessions/" + std::to_string(id) + "/feedforward?format=csv"}};
  const auto iterations = app.repo.list_ilc_iterations(id);
  report::Table history{{"iteration", "trial", "RMS error", "max |e|", "max |feedforward| (" + (unit_in.empty() ? "input units" : unit_in) + ")"},
                        {},
                        {true, false, true, true, true},
                        ""};
  for (const auto& it : iterations) {
    const Json m = Json::parse(it.metrics_json);
    history.rows.push_back({std::to_string(it.iteration), "#" + std::to_string(it.trial_id), length_text(m.at("rms"), unit),
                            length_text(m.at("max"), unit), fmt(m.value("feedforward_max", 0.0))});
  }
  const std::string base = "/api/v1/ilc-sessions/" + std::to_string(id);
  report::Section conv{"Convergence", iterations.empty() ? "No trial has been learned from yet." : "", {}, {history}, {}};
  if (!iterations.empty()) {
    conv.figures.push_back(figure(base, "convergence", 1000, 500, "RMS and max |e| per iteration (log scale)."));
  }
  v.sections.push_back(conv);
  if (!iterations.empty()) {
    const int outputs = axis ? axis->outputs : 1;
    v.sections.push_back({"Tracking error", "", {}, {}, {figure(base, "errors", 1000, 300 * outputs, "Error of the first and the last iteration.")}});
    if (outputs >= 2) v.sections.push_back({"Contour", "", {}, {}, {figure(base, "contour", 900, 1100, "X–Y contour against the reference, with the sharpest corner enlarged.")}});
  }
  v.sections.push_back({"Learned feedforward", "", {}, {}, {figure(base, "feedforward", 1000, 350, "The ILC signal to apply next (learned part).")}});
  return document_response(req, std::move(v));
}

void add_bandwidth_search(report::DocumentView& v, const Json& steps, double best, const std::string& unit, const std::string& base) {
  report::Table t{{"Q bandwidth", "outcome", "iterations", "last RMS", "last max |e|", "reason"}, {}, {true, false, true, true, true, false}, ""};
  for (const auto& s : steps) {
    const Json& h = s.at("history");
    const Json last = h.empty() ? Json::object() : h.back();
    t.rows.push_back({fmt(s.at("bandwidth_hz").get<double>(), "%.0f") + " Hz", s.at("converged").get<bool>() ? "convergent" : "diverged",
                      std::to_string(h.size()), last.contains("rms") ? length_text(last["rms"], unit) : "—",
                      last.contains("max") ? length_text(last["max"], unit) : "—", s.value("reason", std::string())});
  }
  v.sections.push_back({"Q-bandwidth search (seed 002 Fig. 10)",
                        "Highest convergent bandwidth Ω*_LTI = " + fmt(best, "%.0f") + " Hz: each step learns for the stated iterations; "
                        "a step diverges when the error grows past the divergence limit.",
                        {}, {t}, {figure(base, "bandwidth_search", 1000, 550, "RMS error per iteration for each Q bandwidth (dashed: diverged).")}});
}

report::Table segments_table(const Json& segments) {
  report::Table t{{"time", "extent", "up to", "axes"}, {}, {true, true, true, false}, ""};
  for (const auto& s : segments) {
    std::string axes;
    for (const auto& a : s.at("axis")) axes += (axes.empty() ? "" : ", ") + std::to_string(a.get<int>());
    t.rows.push_back({fmt(s.at("time_s").get<double>() * 1e3, "%.1f") + " ms",
                      fmt(s.value("start_s", 0.0) * 1e3, "%.1f") + " – " + fmt(s.value("end_s", 0.0) * 1e3, "%.1f") + " ms",
                      fmt(s.at("frequency_hz").get<double>(), "%.0f") + " Hz", axes});
  }
  return t;
}

}  // namespace

namespace job_parts {

void q_bandwidth_search_sections(const JobView& j, report::DocumentView& v) {
  add_bandwidth_search(v, j.result.at("steps"), j.result.at("max_convergent_hz"), j.output_unit(), j.base());
}

void wvtf_sections(const JobView& j, report::DocumentView& v) {
  v.sections.push_back({"α-segments (seed 002 Table I)", "Times and frequency ranges where the error's energy lies above the LTI bandwidth, found "
                        "automatically (rule: docs/algorithms.md).", {}, {segments_table(j.result.at("alpha_segments"))},
                        {figure(j.base(), "wvtf", 1000, 700, "Wigner–Ville distribution of the error (positive part, log colour) with the α-segments outlined.")}});
}

void ltv_q_tuning_sections(const JobView& j, report::DocumentView& v) {
  const Json& r = j.result;
  const std::string unit = j.output_unit();
  const std::string base = j.base();
  const Json& fb = r.at("feedback_max");
  const Json& lti = r.at("lti_max");
  const Json& ltv = r.at("ltv_max");
  report::Table t{{"axis", "feedback max |e|", "LTI Q (ILC1) max |e|", "reduction", "LTV Q (ILC2) max |e|", "reduction vs ILC1"}, {}, {false, true, true, true, true, true}, ""};
  const auto names = std::vector<std::string>{"X", "Y", "Z", "3", "4", "5"};
  for (std::size_t i = 0; i < fb.size(); ++i) {
    const double f = first_or_value(fb, i), a = first_or_value(lti, i), b = first_or_value(ltv, i);
    t.rows.push_back({fb.size() == 1 ? std::string("—") : names[std::min<std::size_t>(i, 5)], length_text(fb[i], unit), length_text(lti[i], unit),
                      fmt(100.0 * (1 - a / f), "%.0f") + " %", length_text(ltv[i], unit), fmt(100.0 * (1 - b / a), "%.0f") + " %"});
  }
  v.sections.push_back({"Performance (seed 002 Table II)", "Maximum tracking error of the converged learning, per axis.", {}, {t},
                        {figure(base, "errors", 1000, 900, "Tracking error with feedback only, with the LTI Q and with the tuned LTV Q.")}});
  if (r.contains("search")) add_bandwidth_search(v, r["search"]["steps"], r["search"]["max_convergent_hz"], unit, base);
  v.sections.push_back({"α-segments", "Found in the Wigner–Ville distribution of the error converged with the LTI Q at Ω*_LTI = " +
                        fmt(r.at("lti_bandwidth_hz").get<double>(), "%.0f") + " Hz.", {}, {segments_table(r.at("alpha_segments"))},
                        {figure(base, "wvtf", 1000, 900, "Wigner–Ville distribution of the LTI-converged error with the α-segments.")}});
  const Json& prof = r.at("profile");
  std::string alpha = "—";
  if (!prof.at("segments").empty()) {
    alpha = fmt(prof["segments"][0].at("bandwidth_hz").get<double>(), "%.0f") + " Hz over N_α = " +
            std::to_string(prof["segments"][0].at("width_samples").get<int>()) + " samples";
  }
  v.sections.push_back({"Bandwidth profile Ω(k) (seed 002 Fig. 13, 19)", "",
                        {{"Ω_β", fmt(prof.at("beta_hz").get<double>(), "%.0f") + " Hz"}, {"Ω_α", alpha},
                         {"smoothing", std::to_string(prof.at("smoothing_samples").get<int>()) + " samples"},
                         {"profiles tried", std::to_string(r.at("candidates").size())}},
                        {}, {figure(base, "profile", 1000, 450, "The tuned bandwidth profile against the LTI bandwidth.")}});
  v.sections.push_back({"Contour (seed 002 Fig. 17)", "", {}, {}, {figure(base, "contour", 900, 1100, "X–Y contour of feedback, ILC1 and ILC2.")}});
}

void ilc_learning_sections(const JobView& j, report::DocumentView& v) {
  const Json& r = j.result;
  const std::string unit = j.output_unit();
  v.links.push_back({"ILC session " + std::to_string(r["session_id"].get<std::int64_t>()), "/reports/ilc-sessions/" + std::to_string(r["session_id"].get<std::int64_t>())});
  report::Table t{{"iteration", "RMS error", "max |e|"}, {}, {true, true, true}, ""};
  for (const auto& h : r.at("history")) t.rows.push_back({std::to_string(h.at("iteration").get<int>()), length_text(h.at("rms"), unit), length_text(h.at("max"), unit)});
  v.sections.push_back({"Learning", "Status after the run: " + r.value("status", std::string("?")) + ".", {}, {t}, {}});
}

}  // namespace job_parts

void register_ilc_reports(Router& router, App& app) {
  router.get("/reports/ilc-sessions/{id}", "an ILC session: convergence, errors, learned feedforward (HTML)",
             [&app](const Request& req) { return session_page(app, req); });
}

}  // namespace fftune::server
