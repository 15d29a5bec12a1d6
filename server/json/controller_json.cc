#include "server/json/controller_json.h"

#include "server/json/enum_names.h"

#include <limits>

#include "core/common/error.h"
#include "server/http/problem.h"
#include "server/json/model_json.h"

namespace fftune::server {

namespace {

Eigen::VectorXd vector_of(const Json& j) { return as_vector(j, "definition", std::numeric_limits<std::int64_t>::max()); }

Json zpk_json(const Zpk& z) { return {{"zeros", roots_to_json(z.zeros())}, {"poles", roots_to_json(z.poles())}, {"gain", z.gain()}}; }

Eigen::VectorXcd roots_of(const Json& j) {
  Eigen::VectorXcd r(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) r(static_cast<Eigen::Index>(i)) = {j[i][0].get<double>(), j[i][1].get<double>()};
  return r;
}

Zpk zpk_of(const Json& j, double T) { return Zpk(roots_of(j.at("zeros")), roots_of(j.at("poles")), j.at("gain").get<double>(), TimeBase::discrete(T)); }

}  // namespace

Json controller_definition_to_json(const FeedforwardController& c, const AxisModel& axis) {
  Json j = {{"kind", c.kind()}, {"sample_time", c.sample_time_s()}};
  if (c.kind() == "basis" || c.kind() == "iv_basis" || c.kind() == "basis+deltaf") {
    Json terms = Json::array(), units = Json::array();
    for (BasisTerm t : c.basis_spec().terms) {
      terms.push_back(to_string(t));
      units.push_back(coefficient_unit(t, axis.input_unit, axis.output_unit));
    }
    j["basis"] = {{"alignment", to_string(c.basis_spec().alignment)}, {"terms", terms}, {"coefficients", vector_to_json(c.coefficients())},
                  {"units", units}};
  }
  if (const auto& d = c.deltaf()) {
    j["deltaf"] = {{"input", std::string(names::deltaf_inputs().name(d->input))}, {"d", d->d}, {"m", d->m()}, {"n", d->n()}, {"b", vector_to_json(d->b)},
                   {"a", vector_to_json(d->a)}, {"stabilized", d->stabilized}};
  }
  if (const auto& m = c.mdi_part()) {
    j["mdi"] = {{"theta", vector_to_json(m->theta)}, {"taps", m->theta.size()}, {"g0", zpk_json(m->model.g0)}, {"paper_d", m->model.paper_d},
                {"excluded_zeros", roots_to_json(m->model.excluded_zeros)}, {"plant_gain", m->model.plant_gain}};
  }
  if (const auto& f = c.inverse()) {
    j["inverse"] = zpk_json(f->causal());
    j["inverse"]["preview_steps"] = f->preview_steps();
  }
  return j;
}

FeedforwardController controller_from_record(const storage::ControllerRecord& record, const std::optional<Signal>& u_ff) {
  try {
    const Json j = Json::parse(record.definition_json);
    const std::string kind = j.at("kind");
    const double T = j.at("sample_time");
    if (kind == "ilc_signal") {
      if (!u_ff) throw std::invalid_argument("the ILC signal is missing");
      return FeedforwardController::ilc_signal(*u_ff);
    }
    if (kind == "mdi") {
      const Json& m = j.at("mdi");
      MdiModelPart part{zpk_of(m.at("g0"), T), m.at("paper_d").get<int>(), roots_of(m.at("excluded_zeros")), m.at("plant_gain").get<double>()};
      return FeedforwardController::mdi(MdiController{part, vector_of(m.at("theta"))});
    }
    if (kind == "zpetc" || kind == "zmetc" || kind == "nmpzitc") {
      const Json& f = j.at("inverse");
      return FeedforwardController::model_inverse(kind, PreviewFilter(zpk_of(f, T), f.at("preview_steps").get<int>()));
    }
    const Json& b = j.at("basis");
    BasisSpec spec;
    spec.terms = basis_terms_from_json(b.at("terms"), "definition.basis.terms");
    spec.alignment = b.at("alignment") == "planned" ? BasisAlignment::kPlanned : BasisAlignment::kBackwardDifference;
    const Eigen::VectorXd theta = vector_of(b.at("coefficients"));
    if (kind == "basis+deltaf") {
      const Json& d = j.at("deltaf");
      DeltaFModel model;
      model.d = d.at("d");
      model.b = vector_of(d.at("b"));
      model.a = vector_of(d.at("a"));
      const auto input = names::deltaf_inputs().find(d.at("input").get<std::string>());
      if (!input) throw std::invalid_argument("the stored ΔF input \"" + d.at("input").get<std::string>() + "\" is not " + names::deltaf_inputs().joined());
      model.input = *input;
      model.stabilized = d.value("stabilized", false);
      model.sample_time_s = T;
      return FeedforwardController::basis_deltaf(spec, theta, model);
    }
    return FeedforwardController::basis(spec, theta, T);
  } catch (const std::exception& e) {
    throw ApiError(500, "Internal Server Error",
                   "controller " + std::to_string(record.id) + " has a stored definition that does not decode: " + e.what());
  }
}

std::vector<BasisTerm> basis_terms_from_json(const Json& names, const std::string& path) {
  if (!names.is_array() || names.empty()) throw ApiError::bad_request("must be a non-empty array of term names", path);
  std::vector<BasisTerm> terms;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    if (!names[i].is_string()) throw ApiError::bad_request("expected position, velocity, acceleration, jerk or snap", at);
    try {
      terms.push_back(basis_term_from_string(names[i].get<std::string>(), at));
    } catch (const InvalidArgument& e) {
      throw ApiError::bad_request(e.reason(), at);
    }
  }
  return terms;
}

Json controller_plot_names(const storage::ControllerRecord& record) {
  Json plots = Json::array();
  if (record.kind != "ilc_signal") plots.push_back("bode");
  return plots;
}

Json controller_to_json(const storage::ControllerRecord& r) {
  Json j = {{"id", r.id},
            {"axis_id", r.axis_id},
            {"kind", r.kind},
            {"name", r.name},
            {"sample_time", r.sample_time_s},
            {"definition", Json::parse(r.definition_json)},
            {"provenance", Json::parse(r.provenance_json)},
            {"job_id", r.job_id ? Json(*r.job_id) : Json(nullptr)},
            {"fit_error", r.fit_error ? Json(*r.fit_error) : Json(nullptr)},
            {"evaluated_rms", r.evaluated_rms ? Json(*r.evaluated_rms) : Json(nullptr)},
            {"evaluation_count", r.evaluation_count},
            {"created_at", r.stamp.created_at},
            {"created_by", r.stamp.created_by},
            {"plots", controller_plot_names(r)}};
  return j;
}

storage::NewController new_controller(const FeedforwardController& c, const AxisModel& axis, std::int64_t axis_id, const std::string& name,
                                      Json provenance, std::optional<double> fit_error, std::optional<std::int64_t> job_id,
                                      const std::string& created_by) {
  storage::NewController n;
  n.axis_id = axis_id;
  n.kind = c.kind();
  n.name = name;
  n.sample_time_s = c.sample_time_s();
  n.definition_json = dump(controller_definition_to_json(c, axis));
  n.provenance_json = dump(provenance);
  n.job_id = job_id;
  n.fit_error = fit_error;
  if (c.signal()) n.signals.push_back({"u_ff", *c.signal()});
  n.created_by = created_by;
  return n;
}

}  // namespace fftune::server
