#include "server/json/axis_json.h"

#include <cmath>

#include "core/common/error.h"
#include "server/http/problem.h"
#include "server/json/model_json.h"

namespace fftune::server {
namespace {

FeedforwardStructure parse_structure(const Json& def, const std::string& path, FeedforwardStructure fallback) {
  const auto s = optional_string(def, "structure", path, 20);
  if (!s) return fallback;
  if (*s == "parallel") return FeedforwardStructure::kParallel;
  if (*s == "serial") return FeedforwardStructure::kSerial;
  throw ApiError::bad_request("must be \"parallel\" or \"serial\", got '" + *s + "'", join_path(path, "structure"));
}

Eigen::VectorXd per_channel(const Json& value, int channels, const std::string& path) {
  if (value.is_number()) return Eigen::VectorXd::Constant(channels, as_number(value, path));
  Eigen::VectorXd v = as_vector(value, path, channels);
  if (v.size() != channels) {
    throw ApiError::bad_request("needs one value per channel (" + std::to_string(channels) + ") or a single number", path);
  }
  return v;
}

void apply_simulator(const Json& def, AxisModel& axis, const InputLimits& limits) {
  const auto it = def.find("simulator");
  if (it == def.end() || it->is_null()) return;
  const Json& sim = *it;
  const std::string path = "simulator";
  if (!sim.is_object()) throw ApiError::bad_request("must be an object", path);
  for (const auto& [key, _] : sim.items()) {
    if (key != "plant" && key != "noise_std" && key != "seed" && key != "disturbance") {
      throw ApiError::bad_request("unknown field; known: plant, noise_std, seed, disturbance", join_path(path, key));
    }
  }
  if (sim.contains("plant")) {
    StateSpace truth = model_from_json(sim["plant"], axis.sample_time_s, join_path(path, "plant"), limits);
    if (truth.inputs() != axis.plant.inputs() || truth.outputs() != axis.plant.outputs()) {
      throw ApiError::bad_request("must have the nominal plant's " + std::to_string(axis.plant.outputs()) + " outputs and " +
                                      std::to_string(axis.plant.inputs()) + " inputs",
                                  join_path(path, "plant"));
    }
    axis.simulator.plant = std::move(truth);
  }
  if (sim.contains("noise_std")) {
    const Eigen::VectorXd sigma = per_channel(sim["noise_std"], axis.plant.outputs(), join_path(path, "noise_std"));
    if ((sigma.array() < 0.0).any()) throw ApiError::bad_request("must be >= 0", join_path(path, "noise_std"));
    axis.simulator.noise_std = sigma;
  }
  if (auto seed = optional_integer(sim, "seed", path, 0, std::int64_t{1} << 53)) axis.simulator.seed = static_cast<std::uint64_t>(*seed);
  if (sim.contains("disturbance")) {
    const Json& d = sim["disturbance"];
    const std::string dp = join_path(path, "disturbance");
    if (!d.is_object()) throw ApiError::bad_request("must be an object", dp);
    RepeatableDisturbance disturbance;
    disturbance.cogging_amplitude = per_channel(require_field(d, "cogging_amplitude", dp), axis.plant.inputs(),
                                                join_path(dp, "cogging_amplitude"));
    disturbance.cogging_pitch_m = require_positive_number(d, "cogging_pitch", dp);
    axis.simulator.disturbance = disturbance;
  }
}

}  // namespace

std::string structure_name(FeedforwardStructure s) { return s == FeedforwardStructure::kParallel ? "parallel" : "serial"; }

AxisModel axis_model_from_definition(const std::string& name, const Json& def, const InputLimits& limits) {
  if (!def.is_object()) throw ApiError::bad_request("an axis definition must be an object");
  if (const auto preset = optional_string(def, "preset", "", 64)) {
    require_known_fields(def, {"preset", "structure", "simulator", "name"}, "");
    AxisModel axis = [&] {
      try {
        return make_preset(*preset);
      } catch (const InvalidArgument& e) {
        throw ApiError::bad_request(e.reason(), "preset");
      }
    }();
    axis.name = name;
    axis.structure = parse_structure(def, "", axis.structure);
    axis.simulator.structure = axis.structure;
    apply_simulator(def, axis, limits);
    return axis;
  }
  require_known_fields(def, {"sample_time", "plant", "feedback", "structure", "simulator", "units", "description", "name"}, "");
  const double T = require_sample_time(def, "sample_time", "");
  StateSpace plant = model_from_json(require_field(def, "plant", ""), T, "plant", limits);
  StateSpace feedback = model_from_json(require_field(def, "feedback", ""), T, "feedback", limits);
  if (!plant.is_square()) {
    throw ApiError::bad_request("must have as many outputs as inputs (got " + std::to_string(plant.outputs()) + " x " +
                                    std::to_string(plant.inputs()) + ")",
                                "plant");
  }
  if (feedback.inputs() != plant.outputs() || feedback.outputs() != plant.inputs()) {
    throw ApiError::bad_request("must map the plant's " + std::to_string(plant.outputs()) + " outputs to its " +
                                    std::to_string(plant.inputs()) + " inputs",
                                "feedback");
  }
  const FeedforwardStructure structure = parse_structure(def, "", FeedforwardStructure::kParallel);
  std::string input_unit = "", output_unit = "m";
  if (def.contains("units")) {
    const Json& u = def["units"];
    if (!u.is_object()) throw ApiError::bad_request("must be an object {\"input\",\"output\"}", "units");
    input_unit = optional_string(u, "input", "units", 20).value_or("");
    output_unit = optional_string(u, "output", "units", 20).value_or("m");
  }
  VirtualStageConfig sim{plant, feedback, structure, Eigen::VectorXd::Zero(plant.outputs()), 1, std::nullopt};
  AxisModel axis{name, optional_string(def, "description", "", 2000).value_or(""), T, plant, feedback, structure, sim,
                 input_unit, output_unit};
  apply_simulator(def, axis, limits);
  // The loop must be well posed; an unstable closed loop is allowed (reported by the analysis).
  try {
    VirtualStage check(axis.simulator);
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), e.field() == "controller" ? "feedback" : join_path("simulator", e.field()));
  }
  return axis;
}

NewAxisFromJson new_axis_from_json(const Json& body, const InputLimits& limits) {
  const std::string name = require_string(body, "name", "", 200);
  Json def = body;
  def.erase("name");
  normalize_model_definitions(def);
  NewAxisFromJson out{{}, axis_model_from_definition(name, def, limits)};
  out.axis.name = name;
  out.axis.preset = def.value("preset", std::string());
  out.axis.sample_time_s = out.model.sample_time_s;
  out.axis.inputs = out.model.plant.inputs();
  out.axis.outputs = out.model.plant.outputs();
  out.axis.structure = structure_name(out.model.structure);
  out.axis.definition_json = dump(def);
  return out;
}

AxisUpdateFromJson axis_update_from_json(const storage::AxisRecord& current, const Json& patch, const InputLimits& limits) {
  storage::AxisUpdate update;
  Json def = Json::parse(current.definition_json);
  Json changes = patch;
  std::string name = current.name;
  if (auto n = optional_string(patch, "name", "", 200)) {
    name = *n;
    update.name = *n;
  }
  changes.erase("name");
  normalize_model_definitions(changes);
  if (changes.contains("preset") && !def.contains("preset")) {
    throw ApiError::bad_request("an explicit axis cannot become a preset; create a new axis", "preset");
  }
  if (!changes.empty()) def.merge_patch(changes);
  AxisUpdateFromJson out{std::move(update), axis_model_from_definition(name, def, limits)};
  if (!changes.empty()) {
    out.update.definition_json = dump(def);
    out.update.structure = structure_name(out.model.structure);
    out.update.inputs = out.model.plant.inputs();
    out.update.outputs = out.model.plant.outputs();
    // The record follows the definition (a PATCH of preset once left the old preset and sample
    // time in place), and what trials and sessions depend on may change only while there are none.
    const std::string preset = def.value("preset", std::string());
    const double T = out.model.sample_time_s;
    const bool same_time = std::abs(T - current.sample_time_s) <= 1e-12 * current.sample_time_s;
    out.update.preset = preset;
    out.update.sample_time_s = T;
    out.update.require_no_history = preset != current.preset || !same_time || *out.update.inputs != current.inputs ||
                                    *out.update.outputs != current.outputs;
  }
  return out;
}

}  // namespace fftune::server
