// HTML report sections of the feedforward jobs (/reports/jobs/{id}) and the controller page
// (/reports/controllers/{id}).
#include <algorithm>
#include <cmath>
#include <limits>

#include "server/api/api.h"
#include "server/api/job_view_parts.h"
#include "server/api/report_support.h"
#include "server/http/problem.h"
#include "server/json/controller_json.h"

namespace fftune::server {
namespace {

std::string number_or_dash(const Json& v, const char* f = "%.4g") { return v.is_number() ? fmt(v.get<double>(), f) : "—"; }

std::string controller_link(std::int64_t id) { return "/reports/controllers/" + std::to_string(id); }

report::Section fit_section(const Json& fit, const std::string& base, bool with_figure, const std::string& unit_in) {
  report::Table t{{"term", "coefficient", "unit", "standard error"}, {}, {false, true, false, true}, ""};
  for (const auto& [term, value] : fit.at("coefficients").items()) {
    t.rows.push_back({term, fmt(value.get<double>(), "%.6g"), fit.at("units").value(term, ""), fmt(fit.at("standard_errors").at(term).get<double>(), "%.3g")});
  }
  report::Section s{"Basis fit (seed 000 eq. 13–15)",
                    "Least squares of the ILC signal on the planned derivatives by column-pivoted QR of the column-scaled regressor "
                    "(not the normal equations). The paper reports 25 kg, 0.01 kg s and 2.16e-6 kg s² for this plant; the gap on the "
                    "jerk and snap terms is what its Remark 2 explains (they absorb the loop's delay and sampling, not a physical mass).",
                    {{"residual RMS", fmt(fit.at("residual_rms").get<double>()) + " " + unit_in},
                     {"ILC signal RMS", fmt(fit.at("target_rms").get<double>()) + " " + unit_in},
                     {"condition number (scaled columns)", fmt(fit.at("condition_number").get<double>(), "%.3g")},
                     {"condition number (raw)", fmt(fit.at("raw_condition_number").get<double>(), "%.3g")}},
                    {t},
                    {}};
  if (with_figure) s.figures.push_back(figure(base, "basis_fit", 1000, 650, "The ILC signal and the fitted acc/jerk/snap feedforward; below, the residual that ΔF is fitted to."));
  return s;
}

report::Section search_section(const Json& s, const std::string& base, const std::string& unit_in) {
  report::Table t{{"d", "best m", "best n", "output error (stable)", "smallest equation error", "its (m, n)", "its stability"},
                  {}, {true, true, true, true, true, false, false}, ""};
  for (std::size_t i = 0; i < s.at("per_d").size(); ++i) {
    const Json& b = s["per_d"][i];
    const Json& e = s["min_equation_error_per_d"][i];
    t.rows.push_back({std::to_string(b.at("d").get<int>()), std::to_string(b.at("m").get<int>()), std::to_string(b.at("n").get<int>()),
                      number_or_dash(b.at("fit_error")), number_or_dash(e.at("equation_error")),
                      "(" + std::to_string(e.at("m").get<int>()) + ", " + std::to_string(e.at("n").get<int>()) + ")",
                      e.at("stable").get<bool>() ? "stable" : "unstable"});
  }
  std::vector<report::KeyValue> facts;
  if (s.at("best").is_object()) {
    const Json& b = s["best"];
    facts.push_back({"selected ΔF", "d = " + std::to_string(b.at("d").get<int>()) + ", m = " + std::to_string(b.at("m").get<int>()) +
                                         ", n = " + std::to_string(b.at("n").get<int>())});
    facts.push_back({"its output error (RMS)", number_or_dash(b.at("fit_error")) + " " + unit_in});
  } else {
    facts.push_back({"selected ΔF", "none: no candidate is stable"});
  }
  facts.push_back({"residual ILC signal RMS", fmt(s.at("target_rms").get<double>()) + " " + unit_in});
  facts.push_back({"candidates", std::to_string(s.at("candidates_evaluated").get<int>()) + " (" + std::to_string(s.at("stable_count").get<int>()) +
                                     " stable, " + std::to_string(s.at("unstable_count").get<int>()) + " unstable, " +
                                     std::to_string(s.at("rank_deficient_count").get<int>()) + " over-parameterized)"});
  facts.push_back({"selection rule", s.at("selection_rule")});
  return {"ΔF search (seed 000 sec. V-B, VII)",
          "ΔF(z) = z^d B(z)/A(z), fitted by the equation-error least squares for every (d, m, n); the smallest equation error always "
          "belongs to the largest model and is often unstable, so the stable candidates are ranked by the error of the filter as it runs.",
          facts,
          {t},
          {figure(base, "deltaf_per_d", 1000, 550, "Best output error per d (seed 000 Fig. 8a) and the smallest equation error at each d."),
           figure(base, "deltaf_fit", 1000, 650, "The selected ΔF's output against the residual ILC signal (Fig. 8b).")}};
}

report::Section controllers_section(App& app, const Json& ids) {
  report::Table t{{"method", "controller", "kind", "fit error", "evaluated RMS"}, {}, {false, false, false, true, true}, ""};
  for (const auto& [method, id] : ids.items()) {
    const auto c = app.repo.get_controller(id.get<std::int64_t>());
    if (!c) continue;
    t.rows.push_back({method, "#" + std::to_string(c->id), c->kind, c->fit_error ? fmt(*c->fit_error) : "—",
                      c->evaluated_rms ? fmt(*c->evaluated_rms) : "—"});
  }
  report::Section s{"Candidate controllers", "Stored with their provenance; each turns any reference of this axis into feedforward.", {}, {t}, {}};
  return s;
}

}  // namespace

namespace job_parts {

void pipeline_sections(const JobView& j, report::DocumentView& v) {
  App& app = j.app;
  const Json& r = j.result;
  const std::string base = j.base(), unit = j.output_unit(), unit_in = j.input_unit("");
  // Summary: one row per stage and reference, with the reduction against feedback only.
  report::Table t{{"reference", "stage", "RMS error", "max |e|", "RMS vs feedback only"}, {}, {false, false, true, true, true}, ""};
  std::map<std::int64_t, double> feedback_rms;
  for (const auto& s : r.at("stages"))
    if (s.at("name") == "no_feedforward") feedback_rms[s.at("reference_id").get<std::int64_t>()] = s.at("rms");
  for (const auto& s : r.at("stages")) {
    const std::int64_t ref = s.at("reference_id");
    const double ratio = s.at("rms").get<double>() / feedback_rms[ref];
    t.rows.push_back({reference_label(app.repo, ref), stage_label(s.at("name"), true), length_text(s.at("rms"), unit), length_text(s.at("max"), unit),
                      s.at("name") == "no_feedforward" ? "—" : fmt(20.0 * std::log10(ratio), "%.1f") + " dB"});
  }
  // What the job recommends and why, the ΔF it kept or rejected, and the rest it added.
  std::vector<report::KeyValue> facts;
  if (r.contains("recommended")) facts.push_back({"recommended controller", r.at("recommended").get<std::string>() + ": " + r.value("recommendation_reason", "")});
  if (r.contains("deltaf_decision")) {
    const Json& dd = r.at("deltaf_decision");
    std::string text = dd.value("reason", "");
    if (dd.contains("pole_radius") && dd["pole_radius"].is_number())
      text += " (largest pole radius " + fmt(dd["pole_radius"].get<double>(), "%.5f") + ", margin " + fmt(dd.value("pole_margin", 0.0), "%g") + ")";
    if (dd.contains("dc_gain_relative_to_basis") && dd["dc_gain_relative_to_basis"].is_number())
      text += "; ΔF's DC gain " + fmt(dd["dc_gain_relative_to_basis"].get<double>(), "%.3g") + "× the basis coefficient of its input";
    facts.push_back({"ΔF", text});
  }
  if (r.contains("padding") && !r["padding"].value("reason", "").empty()) facts.push_back({"rest added", r["padding"]["reason"].get<std::string>()});
  v.sections.push_back({"Summary (seed 000 Fig. 9)",
                        "The whole procedure: learn ILC on the training reference, fit acc/jerk/snap to it, learn the residual with that "
                        "feedforward applied, fit ΔF to the residual, and evaluate every stage on the training and the other references.",
                        facts,
                        {t},
                        {}});
  v.sections.push_back(fit_section(r.at("basis"), base, true, unit_in));
  v.sections.push_back(search_section(r.at("deltaf"), base, unit_in));
  report::Section errors{"Tracking error (seed 000 Fig. 9, 16)", "Each stage in its own panel (the errors span four decades), with the moving "
                         "average ± moving standard deviation over 42 ms (eq. 17–18: seed 000's 210 samples at 5 kHz; ?window_s= changes it).", {}, {}, {}};
  const auto& ids = r.at("reference_ids");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::string q = "&reference=" + std::to_string(i);
    errors.figures.push_back(figure(base, "errors", 1000, 1040, "Reference " + reference_label(app.repo, ids[i]) + (i == 0 ? " (training)" : ""), q));
    errors.figures.push_back(figure(base, "spectrum", 1000, 550, "Cumulative power spectrum of the error, reference " + reference_label(app.repo, ids[i]), q));
  }
  v.sections.push_back(errors);
  report::Section ctl = controllers_section(app, r.at("controller_ids"));
  ctl.figures.push_back(figure(base, "bode", 1000, 800, "The controllers r → u_ff against the nominal plant inverse (seed 000 Fig. 10)."));
  v.sections.push_back(ctl);
  report::Table h{{"phase", "iteration", "RMS error", "max |e|"}, {}, {false, true, true, true}, ""};
  for (const char* key : {"ilc_history", "residual_history"})
    for (const auto& it : r.at(key))
      h.rows.push_back({std::string(key) == "ilc_history" ? "ILC" : "residual ILC", std::to_string(it.at("iteration").get<int>()),
                        length_text(it.at("rms"), unit), length_text(it.at("max"), unit)});
  v.sections.push_back({"Learning (seed 000 sec. III)", "Model-inversion ILC through T_c^{-1} u_fb with NMPZITC, on the virtual stage.", {}, {h}, {}});
}

void ff_fit_sections(const JobView& j, report::DocumentView& v) {
  v.sections.push_back(fit_section(j.result, j.base(), true, j.input_unit("")));
  v.links.push_back({"controller " + std::to_string(j.result.at("controller_id").get<std::int64_t>()), controller_link(j.result.at("controller_id"))});
}

void deltaf_search_sections(const JobView& j, report::DocumentView& v) {
  v.sections.push_back(search_section(j.result, j.base(), j.input_unit("")));
  if (j.result.contains("controller_id"))
    v.links.push_back({"controller " + std::to_string(j.result.at("controller_id").get<std::int64_t>()), controller_link(j.result.at("controller_id"))});
}

void evaluate_sections(const JobView& j, report::DocumentView& v) {
  const Json& r = j.result;
  const std::string unit = j.output_unit();
  report::Table t{{"reference", "trial", "RMS error", "max |e|"}, {}, {false, false, true, true}, ""};
  for (const auto& e : r.at("evaluations"))
    t.rows.push_back({reference_label(j.app.repo, e.at("reference_id")), "#" + std::to_string(e.at("trial_id").get<std::int64_t>()),
                      length_text(e.at("rms"), unit), length_text(e.at("max"), unit)});
  v.sections.push_back(
      {"Evaluations", "", {}, {t}, {figure(j.base(), "errors", 1000, 300 * static_cast<int>(r.at("evaluations").size()), "Tracking error per reference.")}});
  v.links.push_back({"controller " + std::to_string(r.at("controller_id").get<std::int64_t>()), controller_link(r.at("controller_id"))});
}

void tuning_sections(const JobView& j, report::DocumentView& v, bool mdi) {
  App& app = j.app;
  const Json& r = j.result;
  const std::string base = j.base(), unit = j.output_unit();
  report::Table t{{"task", "reference", "RMS error", "max |e|", "θ (this task)", "condition"}, {}, {true, false, true, true, false, true}, ""};
  for (const auto& h : r.at("history")) {
    std::string theta;
    for (const auto& x : h.at("theta")) theta += (theta.empty() ? "" : ", ") + fmt(x.get<double>(), "%.4g");
    t.rows.push_back({std::to_string(h.at("iteration").get<int>() + 1), reference_label(app.repo, h.at("reference_id")), length_text(h.at("rms"), unit),
                      length_text(h.at("max"), unit), theta, fmt(h.at("condition_number").get<double>(), "%.3g")});
  }
  std::string text = std::string("Status: ") + r.value("status", std::string("?")) + ".";
  if (r.contains("final"))
    text += " Final controller on the last reference: RMS " + length_text(r["final"].at("rms"), unit) + ", max " + length_text(r["final"].at("max"), unit) + ".";
  if (r.contains("outcome")) text += " Run: " + r["outcome"].get<std::string>() + ".";
  report::Section sec{mdi ? "MDI-ILC per task (seed 003 Procedure 1)" : "IV tuning per task (seed 001 Procedure 1)", text, {}, {t},
                      {figure(base, "iterations", 1000, 700, "RMS and max error per task (dotted: the reference changes).")}};
  if (r.contains("controller_id")) {
    sec.figures.push_back(figure(base, "errors", 1000, 300, "Error of the final controller on the last reference."));
    sec.figures.push_back(figure(base, "bode", 1000, 800, "The tuned controller r → u_ff against the nominal plant inverse."));
    v.links.push_back({"controller " + std::to_string(r.at("controller_id").get<std::int64_t>()), controller_link(r.at("controller_id"))});
  }
  if (r.contains("session_id")) v.links.push_back({"tuning session (JSON)", "/api/v1/tuning-sessions/" + std::to_string(r["session_id"].get<std::int64_t>())});
  v.sections.push_back(sec);
}

void compare_sections(const JobView& j, report::DocumentView& v) {
  App& app = j.app;
  const Json& r = j.result;
  const std::string base = j.base(), unit = j.output_unit();
  const auto methods = r.at("methods").get<std::vector<std::string>>();
  for (const char* which : {"rms", "max"}) {
    report::Table t{{"iteration", "reference"}, {}, {true, false}, ""};
    for (const auto& m : methods) {
      t.headers.push_back(m);
      t.numeric.push_back(true);
    }
    for (const auto& row : r.at("iterations")) {
      std::vector<std::string> cells{std::to_string(row.at("iteration").get<int>() + 1), reference_label(app.repo, row.at("reference_id"))};
      double best = std::numeric_limits<double>::infinity();
      for (const auto& m : methods) best = std::min(best, row.at(which).at(m).get<double>());
      for (const auto& m : methods) {
        const double x = row.at(which).at(m);
        cells.push_back(length_text(x, unit) + (x == best ? " ★" : ""));
      }
      t.rows.push_back(cells);
    }
    v.sections.push_back({std::string(which) == "rms" ? "RMS error per iteration (seed 003 Tables 1–2; ★ best)" : "Max |e| per iteration",
                          "", {}, {t}, {}});
  }
  v.sections.push_back({"Figures (seed 003 Fig. 9, 11)", "", {}, {},
                        {figure(base, "iterations", 1000, 700, "RMS and max error per iteration for every method."),
                         figure(base, "errors", 1000, 240 * static_cast<int>(methods.size()), "Each method's error in the last iteration.")}});
  v.sections.push_back(controllers_section(app, r.at("controller_ids")));
}

}  // namespace job_parts

namespace {

Response controller_page(App& app, const Request& req) {
  std::int64_t id = 0;
  try {
    id = req.path_id("id");
  } catch (const ApiError&) {
    return Response::html(404, report::render_message("Controller not found", "There is no controller '" + req.path_params.at("id") + "'."));
  }
  const auto c = app.repo.get_controller(id);
  if (!c) return Response::html(404, report::render_message("Controller not found", "There is no controller " + std::to_string(id) + "."));
  const auto axis = app.repo.get_axis(c->axis_id);
  const std::string unit = axis_unit(app, c->axis_id);
  // The feedforward's unit: the plant input's for a parallel axis, the output's for a serial one.
  std::string unit_ff;
  if (axis) {
    const AxisView view = app.axes.get(app.repo, c->axis_id, app.limits);
    unit_ff = view.model->structure == FeedforwardStructure::kParallel ? view.model->input_unit : view.model->output_unit;
  }
  const Json def = Json::parse(c->definition_json);
  const Json prov = Json::parse(c->provenance_json);
  report::DocumentView v;
  v.title = "Controller " + std::to_string(id) + ": " + c->kind;
  v.subtitle = c->name + " · " + (axis ? axis->name : "?");
  v.facts = {{"kind", c->kind},
             {"sample time", fmt(c->sample_time_s * 1e6, "%.4g") + " µs"},
             {"fit error (RMS)", c->fit_error ? fmt(*c->fit_error) + (unit_ff.empty() ? "" : " " + unit_ff) : "—"},
             {"evaluated RMS (newest)", c->evaluated_rms ? length_text(*c->evaluated_rms, unit) : "not evaluated"},
             {"evaluations", std::to_string(c->evaluation_count)},
             {"created", c->stamp.created_at + " by " + c->stamp.created_by}};
  v.links = {{"controller (JSON)", "/api/v1/controllers/" + std::to_string(id)}, {"axis " + std::to_string(c->axis_id), "/reports/axes/" + std::to_string(c->axis_id)}};
  // Provenance chain: job → ILC session → reference.
  std::vector<report::KeyValue> chain;
  if (c->job_id) {
    chain.push_back({"job", "#" + std::to_string(*c->job_id) + " (" + prov.value("job_kind", std::string("?")) + ")"});
    v.links.push_back({"job " + std::to_string(*c->job_id), "/reports/jobs/" + std::to_string(*c->job_id)});
  }
  if (prov.contains("ilc_session_id")) {
    const std::int64_t s = prov["ilc_session_id"];
    chain.push_back({"ILC session", "#" + std::to_string(s) + ", iteration " + std::to_string(prov.value("iteration", 0))});
    v.links.push_back({"ILC session " + std::to_string(s), "/reports/ilc-sessions/" + std::to_string(s)});
  }
  if (prov.contains("reference_id")) chain.push_back({"fitted on reference", reference_label(app.repo, prov["reference_id"])});
  if (prov.contains("base_controller_id")) {
    chain.push_back({"base controller", "#" + std::to_string(prov["base_controller_id"].get<std::int64_t>())});
    v.links.push_back({"base controller", controller_link(prov["base_controller_id"])});
  }
  if (prov.contains("schedule")) chain.push_back({"tuned on the schedule", prov["schedule"].dump()});
  v.sections.push_back({"Provenance", "", chain, {}, {}});
  // Parameters with units.
  report::Section params{"Structure and parameters", "", {}, {}, {}};
  if (def.contains("basis")) {
    const Json& b = def["basis"];
    report::Table t{{"term", "coefficient", "unit"}, {}, {false, true, false}, ""};
    for (std::size_t i = 0; i < b.at("terms").size(); ++i)
      t.rows.push_back({b["terms"][i], fmt(b["coefficients"][i].get<double>(), "%.6g"), b["units"][i]});
    params.text = b.at("alignment") == "planned" ? "u_ff = Σ θ_i d^(i): the planned derivatives (seed 000 eq. 13)."
                                                  : "u_ff = Σ θ_i ψ_i(z^-1) r: backward differences (seed 001 eq. 6).";
    params.tables.push_back(t);
  }
  if (def.contains("deltaf")) {
    const Json& d = def["deltaf"];
    params.facts.push_back({"ΔF(z)", "z^" + std::to_string(d.at("d").get<int>()) + " B(z)/A(z), m = " + std::to_string(d.at("m").get<int>()) +
                                         ", n = " + std::to_string(d.at("n").get<int>()) + ", driven by the planned " + d.at("input").get<std::string>()});
    const auto list = [](const Json& values) {
      std::string out;
      for (const auto& x : values) out += (out.empty() ? "" : ", ") + fmt(x.get<double>(), "%.6g");
      return out;
    };
    // b_k in feedforward units per unit of the planned derivative (m/s⁴ of snap, m/s² of acceleration).
    const bool snap = d.at("input") == "snap";
    const std::string b_unit = unit_ff.empty() ? "" : " (" + unit_ff + (snap ? " s⁴/" : " s²/") + unit + ")";
    params.facts.push_back({"B(z) coefficients b₀ … b_m" + b_unit, list(d.at("b"))});
    params.facts.push_back({"A(z) coefficients 1, a₁ … a_n", list(d.at("a"))});
  }
  if (def.contains("mdi")) {
    const Json& m = def["mdi"];
    std::string theta;
    for (const auto& x : m.at("theta")) theta += (theta.empty() ? "" : ", ") + fmt(x.get<double>(), "%.6g");
    params.text = "u_ff = Σ θ_j z^-j C_mb r with C_mb = A/(z^d B_s) from the nominal model (seed 003 eq. 16–20).";
    params.facts = {{"θ", theta}, {"d of eq. 16", std::to_string(m.at("paper_d").get<int>())},
                    {"zeros left out of C_mb", std::to_string(m.at("excluded_zeros").size())}};
  }
  if (def.contains("inverse")) {
    params.facts = {{"preview", std::to_string(def["inverse"].at("preview_steps").get<int>()) + " samples"},
                    {"poles", std::to_string(def["inverse"].at("poles").size())}, {"zeros", std::to_string(def["inverse"].at("zeros").size())}};
  }
  if (c->kind != "ilc_signal") params.figures.push_back(figure("/api/v1/controllers/" + std::to_string(id), "bode", 1000, 800, "r → u_ff against the nominal plant inverse."));
  v.sections.push_back(params);
  report::Table e{{"reference", "trial", "job", "RMS error", "max |e|", "when"}, {}, {false, false, false, true, true, false}, ""};
  for (const auto& ev : app.repo.list_controller_evaluations(id)) {
    e.rows.push_back({reference_label(app.repo, ev.reference_id), ev.trial_id ? "#" + std::to_string(*ev.trial_id) : "—",
                      ev.job_id ? "#" + std::to_string(*ev.job_id) : "—", length_text(ev.rms, unit), length_text(ev.max_abs, unit), ev.created_at});
  }
  v.sections.push_back({"Evaluations", e.rows.empty() ? "Not evaluated yet: submit an evaluate job." : "", {}, {e}, {}});
  return document_response(req, std::move(v));
}

}  // namespace

namespace {

Response tuning_page(App& app, const Request& req) {
  std::int64_t id = 0;
  try {
    id = req.path_id("id");
  } catch (const ApiError&) {
    return Response::html(404, report::render_message("Tuning session not found", "There is no tuning session '" + req.path_params.at("id") + "'."));
  }
  const auto s = app.repo.get_tuning_session(id);
  if (!s) return Response::html(404, report::render_message("Tuning session not found", "There is no tuning session " + std::to_string(id) + "."));
  const auto axis = app.repo.get_axis(s->axis_id);
  const std::string unit = axis_unit(app, s->axis_id);
  const Json p = Json::parse(s->settings_json);
  report::DocumentView v;
  v.title = "Tuning session " + std::to_string(id) + ": " + s->method;
  v.subtitle = (axis ? axis->name : "?") + " · " + (s->stage == "sim" ? "virtual stage" : "lab stage");
  v.refresh_seconds = s->status == "running" ? 2 : 0;
  std::string theta;
  for (const auto& x : Json::parse(s->theta_json)) theta += (theta.empty() ? "" : ", ") + fmt(x.get<double>(), "%.5g");
  v.facts = {{"status", s->status + (s->status_reason.empty() ? "" : " — " + s->status_reason)},
             {"tasks learned from", std::to_string(s->iteration) + " of at most " + std::to_string(p.value("max_tasks", 0))},
             {"method", s->method + (s->method == "mdi" ? " (seed 003 Procedure 1)" : " (seed 001 Procedure 1)")},
             {"estimator", p.value("estimator", std::string("?"))},
             {"θ for the next task", theta},
             {"u_limit", p["u_limit"].is_null() ? std::string("none") : fmt(p["u_limit"].get<double>())},
             {"created", s->stamp.created_at + " by " + s->stamp.created_by}};
  v.links = {{"session (JSON)", "/api/v1/tuning-sessions/" + std::to_string(id)}, {"axis " + std::to_string(s->axis_id), "/reports/axes/" + std::to_string(s->axis_id)}};
  const auto tasks = app.repo.list_tuning_tasks(id);
  report::Table t{{"task", "reference", "trial", "RMS error", "max |e|", "θ (this task)"}, {}, {true, false, false, true, true, false}, ""};
  for (const auto& task : tasks) {
    const Json m = Json::parse(task.metrics_json);
    std::string th;
    for (const auto& x : Json::parse(task.theta_json)) th += (th.empty() ? "" : ", ") + fmt(x.get<double>(), "%.4g");
    t.rows.push_back({std::to_string(task.iteration + 1), reference_label(app.repo, task.reference_id), "#" + std::to_string(task.trial_id),
                      length_text(m.at("rms"), unit), length_text(m.at("max"), unit), th});
  }
  report::Section sec{"Tasks", tasks.empty() ? "No task has been learned from yet." : "", {}, {t}, {}};
  if (!tasks.empty()) sec.figures.push_back(figure("/api/v1/tuning-sessions/" + std::to_string(id), "iterations", 1000, 700, "RMS and max error per task (dotted: the reference changes)."));
  v.sections.push_back(sec);
  return document_response(req, std::move(v));
}

}  // namespace

void register_ff_reports(Router& router, App& app) {
  router.get("/reports/tuning-sessions/{id}", "a tuning session: θ, tasks, error per task (HTML)", [&app](const Request& req) { return tuning_page(app, req); });
  router.get("/reports/controllers/{id}", "a controller: structure, parameters with units, provenance, Bode, evaluations (HTML)",
             [&app](const Request& req) { return controller_page(app, req); });
}

}  // namespace fftune::server
