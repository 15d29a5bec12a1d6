#include "server/json/model_json.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/minimal_realization.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

/// Rethrows core argument errors with the JSON path prefixed.
template <typename F>
auto at_path(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), join_path(path, e.field()));
  } catch (const NumericalFailure& e) {
    throw ApiError::unprocessable(std::string("numerical failure: ") + e.what(), path);
  }
}

StateSpace entry_from_json(const Json& model, double T, const std::string& path, const InputLimits& limits);

StateSpace tf_matrix_from_json(const Json& model, double T, const std::string& path, const InputLimits& limits) {
  const Json& entries = require_field(model, "entries", path);
  const std::string ep = join_path(path, "entries");
  if (!entries.is_array() || entries.empty() || !entries[0].is_array() || entries[0].empty()) {
    throw ApiError::bad_request("must be a non-empty array of rows of models", ep);
  }
  const std::size_t p = entries.size(), m = entries[0].size();
  if (static_cast<int>(p) > limits.max_channels || static_cast<int>(m) > limits.max_channels) {
    throw ApiError::bad_request("more than " + std::to_string(limits.max_channels) + " rows or columns", ep);
  }
  std::vector<StateSpace> blocks;
  Eigen::Index realized = 0;  // states of the entry-by-entry realization, before it is made minimal
  for (std::size_t i = 0; i < p; ++i) {
    if (!entries[i].is_array() || entries[i].size() != m) {
      throw ApiError::bad_request("row has " + std::to_string(entries[i].size()) + " entries, row 0 has " + std::to_string(m),
                                  ep + "[" + std::to_string(i) + "]");
    }
    for (std::size_t j = 0; j < m; ++j) {
      const std::string pp = ep + "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
      StateSpace e = entry_from_json(entries[i][j], T, pp, limits);
      if (!e.is_siso()) throw ApiError::bad_request("each entry of a tf_matrix must be SISO", pp);
      realized += e.states();
      if (realized > limits.max_model_order) {
        throw ApiError::bad_request("the entries up to this one realize to " + std::to_string(realized) +
                                        " states (their orders and delay_samples summed); at most " +
                                        std::to_string(limits.max_model_order) + " (give a MIMO model of higher order as \"ss\")",
                                    pp);
      }
      blocks.push_back(std::move(e));
    }
  }
  // G = E_out · diag(G_ij) · E_in: entry (i, j) reads input j and adds to output i.
  const TimeBase tb = TimeBase::discrete(T);
  Eigen::MatrixXd Ein = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p * m), static_cast<Eigen::Index>(m));
  Eigen::MatrixXd Eout = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p * m));
  for (std::size_t i = 0; i < p; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const auto k = static_cast<Eigen::Index>(i * m + j);
      Ein(k, static_cast<Eigen::Index>(j)) = 1.0;
      Eout(static_cast<Eigen::Index>(i), k) = 1.0;
    }
  }
  return series(series(StateSpace::gain(Ein, tb), append(blocks)), StateSpace::gain(Eout, tb));
}

StateSpace entry_from_json(const Json& model, double T, const std::string& path, const InputLimits& limits) {
  if (!model.is_object()) throw ApiError::bad_request("a model must be an object with a \"type\"", path);
  const std::string type = require_string(model, "type", path, 20);
  const std::string domain = optional_string(model, "domain", path, 4).value_or("z");
  if (domain != "z" && domain != "s") throw ApiError::bad_request("must be \"z\" or \"s\"", join_path(path, "domain"));
  const bool continuous = domain == "s";
  const double delay_s = optional_number(model, "delay_s", path).value_or(0.0);
  const int pade_order = static_cast<int>(optional_integer(model, "pade_order", path, 1, 10).value_or(2));
  const int delay_k = static_cast<int>(optional_integer(model, "delay_samples", path, 0, limits.max_model_order).value_or(0));
  if (delay_s != 0.0 && !continuous) {
    throw ApiError::bad_request("delay_s needs \"domain\":\"s\"; a discrete model takes delay_samples", join_path(path, "delay_s"));
  }
  if (delay_k != 0 && continuous) {
    throw ApiError::bad_request("delay_samples is for discrete models; use delay_s with \"domain\":\"s\"", join_path(path, "delay_samples"));
  }
  if (delay_s < 0.0) throw ApiError::bad_request("must be >= 0", join_path(path, "delay_s"));
  // How an s-domain model becomes discrete. Absent means zero-order hold: what every stored
  // definition without the field was discretized by (new ones get their default written in by
  // normalize_model_definitions).
  const std::string method = optional_string(model, "discretization", path, 10).value_or("zoh");
  if (model.contains("discretization")) {
    if (!continuous) throw ApiError::bad_request("is for \"domain\":\"s\" models; this one is discrete", join_path(path, "discretization"));
    if (method != "zoh" && method != "tustin" && method != "matched")
      throw ApiError::bad_request("expected zoh, tustin or matched, got '" + method + "'", join_path(path, "discretization"));
  }
  const double prewarp_hz = optional_number(model, "prewarp_hz", path).value_or(0.0);
  if (model.contains("prewarp_hz") && method != "tustin")
    throw ApiError::bad_request("is for \"discretization\":\"tustin\"", join_path(path, "prewarp_hz"));
  if (model.contains("prewarp_hz") && !(prewarp_hz > 0.0 && prewarp_hz < 0.5 / T))
    throw ApiError::bad_request("must be > 0 and below the Nyquist frequency " + format_number(0.5 / T) + " Hz", join_path(path, "prewarp_hz"));
  if (auto own = optional_number(model, "sample_time", path); own && !continuous && std::abs(*own - T) > 1e-12 * T) {
    throw ApiError::bad_request("differs from the axis sample time " + std::to_string(T) + " s", join_path(path, "sample_time"));
  }
  const TimeBase tb = continuous ? TimeBase::continuous() : TimeBase::discrete(T);
  StateSpace sys = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), tb);
  if (type == "tf") {
    const Eigen::VectorXd num = as_vector(require_field(model, "num", path), join_path(path, "num"), limits.max_model_order + 1);
    const Eigen::VectorXd den = as_vector(require_field(model, "den", path), join_path(path, "den"), limits.max_model_order + 1);
    sys = at_path(path, [&] { return to_state_space(TransferFunction(num, den, tb)); });
  } else if (type == "zpk") {
    const Eigen::VectorXcd z = roots_from_json(require_field(model, "zeros", path), join_path(path, "zeros"), limits);
    const Eigen::VectorXcd p = roots_from_json(require_field(model, "poles", path), join_path(path, "poles"), limits);
    const double k = require_number(model, "gain", path);
    sys = at_path(path, [&] { return to_state_space(Zpk(z, p, k, tb)); });
  } else if (type == "ss") {
    const int maxn = limits.max_model_order, maxc = limits.max_channels;
    const Eigen::MatrixXd A = as_matrix(require_field(model, "A", path), join_path(path, "A"), maxn, maxn);
    const Eigen::MatrixXd B = as_matrix(require_field(model, "B", path), join_path(path, "B"), maxn, maxc);
    const Eigen::MatrixXd C = as_matrix(require_field(model, "C", path), join_path(path, "C"), maxc, maxn);
    const Eigen::MatrixXd D = as_matrix(require_field(model, "D", path), join_path(path, "D"), maxc, maxc);
    sys = at_path(path, [&] { return StateSpace(A, B, C, D, tb); });
  } else if (type == "tf_matrix") {
    if (continuous || delay_s != 0.0) {
      throw ApiError::bad_request("give the domain and delays on the entries of a tf_matrix", join_path(path, "domain"));
    }
    return tf_matrix_from_json(model, T, path, limits);
  } else {
    throw ApiError::bad_request("unknown model type '" + type + "'; known: tf, zpk, ss, tf_matrix", join_path(path, "type"));
  }
  if (sys.states() > limits.max_model_order) {
    throw ApiError::bad_request("model order " + std::to_string(sys.states()) + " exceeds " + std::to_string(limits.max_model_order), path);
  }
  // Each delay adds states per input (k for z^{-k}, pade_order for a Padé e^{-sτ}); the order limit
  // bounds the realization the minimal-realization step works on (O(n³)), delays included.
  const int delay_states = continuous ? (delay_s > 0.0 ? pade_order : 0) : delay_k;
  if (const Eigen::Index total = sys.states() + static_cast<Eigen::Index>(delay_states) * sys.inputs(); total > limits.max_model_order) {
    throw ApiError::bad_request("the model with its delay has " + std::to_string(total) + " states (" + std::to_string(sys.states()) +
                                    " + " + std::to_string(delay_states) + " per input); at most " +
                                    std::to_string(limits.max_model_order),
                                join_path(path, continuous ? "delay_s" : "delay_samples"));
  }
  if (continuous) {
    if (delay_s > 0.0) {
      const StateSpace d = at_path(join_path(path, "delay_s"), [&] { return to_state_space(pade(delay_s, pade_order)); });
      std::vector<StateSpace> delays(static_cast<std::size_t>(sys.inputs()), d);
      sys = series(append(delays), sys);
    }
    if (method == "tustin") {
      sys = at_path(path, [&] { return discretize_tustin(sys, T, prewarp_hz); });
    } else if (method == "matched") {
      sys = at_path(path, [&] { return discretize_matched(sys, T); });
    } else {
      sys = at_path(path, [&] { return discretize_zoh(sys, T); });
    }
  } else if (delay_k > 0) {
    sys = series(delay_chain(delay_k, sys.inputs(), tb), sys);
  }
  return sys;
}

}  // namespace

StateSpace model_from_json(const Json& model, double sample_time_s, const std::string& path, const InputLimits& limits) {
  const StateSpace sys = entry_from_json(model, sample_time_s, path, limits);
  return at_path(path, [&] { return minimal_realization(sys); });
}

Eigen::VectorXcd roots_from_json(const Json& value, const std::string& path, const InputLimits& limits) {
  if (!value.is_array()) throw ApiError::bad_request("must be an array of [re, im] pairs", path);
  if (static_cast<int>(value.size()) > limits.max_model_order) {
    throw ApiError::bad_request("more than " + std::to_string(limits.max_model_order) + " roots", path);
  }
  Eigen::VectorXcd r(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    const Json& v = value[i];
    if (v.is_number()) {
      r(static_cast<Eigen::Index>(i)) = as_number(v, p);
    } else if (v.is_array() && v.size() == 2) {
      r(static_cast<Eigen::Index>(i)) = {as_number(v[0], p + "[0]"), as_number(v[1], p + "[1]")};
    } else {
      throw ApiError::bad_request("must be [re, im] or a real number", p);
    }
  }
  return r;
}

Json roots_to_json(const Eigen::VectorXcd& r) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < r.size(); ++i) a.push_back({r(i).real(), r(i).imag()});
  return a;
}

Json matrix_to_json(const Eigen::MatrixXd& M) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

Json model_to_json(const StateSpace& sys) {
  const double T = sys.time_base().sample_time_s();
  if (!sys.is_siso()) {
    return {{"type", "ss"},
            {"sample_time", T},
            {"A", matrix_to_json(sys.A())},
            {"B", matrix_to_json(sys.B())},
            {"C", matrix_to_json(sys.C())},
            {"D", matrix_to_json(sys.D())}};
  }
  const auto roots = roots_to_json;
  // The factored form is for display: an approximate one is shown with its error (every
  // computation uses the state space).
  const FactoredForm shown = factored_form(sys);
  const Zpk& zpk = shown.zpk;
  Json out = {{"type", "zpk"}, {"sample_time", T}, {"zeros", roots(zpk.zeros())}, {"poles", roots(zpk.poles())}, {"gain", zpk.gain()}};
  out["factored_form"] = {{"verified", shown.verified}, {"relative_error", std::isfinite(shown.relative_error) ? shown.relative_error : 1e300},
                          {"worst_frequency_hz", shown.worst_frequency_hz}};
  if (!shown.problem.empty()) out["factored_form"]["problem"] = shown.problem;
  const TransferFunction tf = to_transfer_function(zpk);
  out["tf"] = {{"num", std::vector<double>(tf.num().data(), tf.num().data() + tf.num().size())},
               {"den", std::vector<double>(tf.den().data(), tf.den().data() + tf.den().size())}};
  return out;
}

namespace {

void normalize_model(Json& model, const std::string& path, const char* default_method) {
  if (!model.is_object()) return;  // model_from_json names it
  // A merge patch deletes a field with null: such keys are not fields of the model.
  Json present = Json::object();
  for (auto it = model.begin(); it != model.end(); ++it)
    if (!it.value().is_null()) present[it.key()] = it.value();
  const auto require_known = [&](std::initializer_list<const char*> known) { require_known_fields(present, known, path); };
  const std::string type = model.value("type", std::string());
  if (type == "tf_matrix") {
    require_known({"type", "entries", "sample_time"});
    if (model.contains("entries") && model["entries"].is_array()) {
      for (std::size_t i = 0; i < model["entries"].size(); ++i) {
        Json& row = model["entries"][i];
        if (!row.is_array()) continue;
        for (std::size_t j = 0; j < row.size(); ++j)
          normalize_model(row[j], join_path(path, "entries") + "[" + std::to_string(i) + "][" + std::to_string(j) + "]", default_method);
      }
    }
    return;
  }
  if (type == "tf") {
    require_known({"type", "num", "den", "domain", "delay_s", "pade_order", "delay_samples", "sample_time", "discretization", "prewarp_hz"});
  } else if (type == "zpk") {
    require_known({"type", "zeros", "poles", "gain", "domain", "delay_s", "pade_order", "delay_samples", "sample_time", "discretization", "prewarp_hz"});
  } else if (type == "ss") {
    require_known({"type", "A", "B", "C", "D", "domain", "delay_s", "pade_order", "delay_samples", "sample_time", "discretization", "prewarp_hz"});
  }
  if (present.value("domain", std::string("z")) == "s" && !present.contains("discretization")) model["discretization"] = default_method;
}

}  // namespace

void normalize_model_definitions(Json& def) {
  if (!def.is_object()) return;
  if (def.contains("plant")) normalize_model(def["plant"], "plant", "zoh");
  if (def.contains("feedback")) normalize_model(def["feedback"], "feedback", "tustin");
  if (def.contains("simulator") && def["simulator"].is_object() && def["simulator"].contains("plant"))
    normalize_model(def["simulator"]["plant"], "simulator.plant", "zoh");
}

}  // namespace fftune::server
