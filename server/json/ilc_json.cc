#include "server/json/ilc_json.h"

#include "server/json/enum_names.h"

#include <cmath>

#include "core/common/error.h"
#include "core/ilc/bandwidth_profile.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

Json per_channel(const Eigen::VectorXd& v) {
  if (v.size() == 1) return v(0);
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd from_per_channel(const Json& j) {
  if (j.is_number()) return Eigen::VectorXd::Constant(1, j.get<double>());
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Json normalize_q(const Json& q, double T, Eigen::Index N) {
  if (q.is_null()) return {{"type", "none"}};
  if (!q.is_object()) throw ApiError::bad_request("must be an object with a type", "q");
  const std::string type = require_string(q, "type", "q", 20);
  const double nyquist = 0.5 / T;
  auto support = [&](std::int64_t fallback) { return optional_integer(q, "support", "q", 1, 100000).value_or(fallback); };
  Json out = {{"type", type}};
  if (type == "none") return out;
  if (type == "gaussian" || type == "butterworth") {
    const double bw = require_positive_number(q, "bandwidth_hz", "q");
    if (bw > nyquist) throw ApiError::bad_request("above the Nyquist frequency " + std::to_string(nyquist) + " Hz", "q.bandwidth_hz");
    out["bandwidth_hz"] = bw;
    out["support"] = support(50);
    if (type == "butterworth") out["order"] = optional_integer(q, "order", "q", 1, 10).value_or(2);
  } else if (type == "gaussian_ltv") {
    out["beta_hz"] = require_positive_number(q, "beta_hz", "q");
    out["support"] = support(50);
    out["smoothing_samples"] = optional_integer(q, "smoothing_samples", "q", 0, 100000).value_or(5);
    Json segments = Json::array();
    const Json& s = q.contains("segments") ? q["segments"] : Json::array();
    if (!s.is_array()) throw ApiError::bad_request("must be an array", "q.segments");
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::string p = "q.segments[" + std::to_string(i) + "]";
      segments.push_back({{"time_s", require_number(s[i], "time_s", p)},
                          {"bandwidth_hz", require_positive_number(s[i], "bandwidth_hz", p)},
                          {"width_samples", require_integer(s[i], "width_samples", p, 1, 100000)}});
    }
    out["segments"] = segments;
  } else {
    throw ApiError::bad_request("unknown Q type '" + type + "'; known: none, gaussian, butterworth, gaussian_ltv", "q.type");
  }
  (void)N;
  return out;
}

QFilter q_from_json(const Json& q, double T, Eigen::Index N) {
  const std::string type = q.at("type");
  if (type == "none") return QFilter::none();
  const int support = q.at("support").get<int>();
  if (type == "gaussian") return QFilter::gaussian(q.at("bandwidth_hz"), support, T);
  if (type == "butterworth") return QFilter::butterworth(q.at("bandwidth_hz"), q.at("order").get<int>(), support, T);
  BandwidthProfileSpec spec{q.at("beta_hz").get<double>(), {}, q.at("smoothing_samples").get<int>()};
  for (const auto& s : q.at("segments")) spec.segments.push_back({s.at("time_s"), s.at("bandwidth_hz"), s.at("width_samples").get<int>()});
  return QFilter::gaussian_ltv(bandwidth_profile(spec, N, T), support, T);
}

/// Maps core argument errors to 400 with "q." or the field as given.
template <typename F>
auto core(F&& f, const std::string& prefix) -> decltype(f()) {
  try {
    return f();
  } catch (const InvalidArgument& e) {
    const std::string field = e.field();
    const bool q_field = field.rfind("segments", 0) == 0 || field == "beta_hz" || field == "bandwidth_hz" || field == "support" ||
                         field == "profile" || field == "smoothing_samples" || field == "order";
    throw ApiError::bad_request(e.reason(), q_field ? prefix + field : field);
  }
}

}  // namespace

IlcStatus ilc_status_from_string(const std::string& s) {
  // "running": a job was learning on it when the daemon stopped; the learner waits for a trial
  // again (ilc_run resumes it from its until_iteration).
  if (s == "running") return IlcStatus::kWaitingForTrial;
  if (const auto status = names::ilc_statuses().find(s)) return *status;
  throw std::invalid_argument("the stored ILC session status \"" + s + "\" is not running, " + names::ilc_statuses().joined());
}

Json normalize_ilc_parameters(const Json& body, const AxisModel& axis, Eigen::Index N) {
  static const char* const known[] = {"reference_id", "stage", "algorithm", "gamma", "q", "max_iterations", "u_limit",
                                      "divergence_growth", "convergence_tolerance", "tc_inverse", "we", "wu", "wdu", "base_controller_id"};
  for (const auto& [key, _] : body.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) throw ApiError::bad_request("unknown field", key);
  }
  const double T = axis.sample_time_s;
  Json p;
  // Checked against the repository by the caller (it exists, on this axis): base_feedforward().
  if (body.contains("base_controller_id")) p["base_controller_id"] = require_integer(body, "base_controller_id", "", 1, std::int64_t{1} << 62);
  p["stage"] = optional_string(body, "stage", "", 10).value_or("sim");
  if (p["stage"] != "sim" && p["stage"] != "lab") throw ApiError::bad_request("must be sim or lab", "stage");
  const bool siso_parallel = axis.plant.is_siso() && axis.structure == FeedforwardStructure::kParallel;
  p["algorithm"] = optional_string(body, "algorithm", "", 20).value_or(siso_parallel ? "tc_inversion" : "model_inversion");
  if (!names::ilc_algorithms().find(p["algorithm"].get<std::string>()))
    throw ApiError::bad_request("must be " + names::ilc_algorithms().joined(), "algorithm");
  p["gamma"] = optional_number(body, "gamma", "").value_or(1.0);
  p["q"] = normalize_q(body.contains("q") ? body["q"] : Json(), T, N);
  p["max_iterations"] = optional_integer(body, "max_iterations", "", 1, 10000).value_or(10);
  const auto u_limit = optional_number(body, "u_limit", "");
  if (!u_limit && p["stage"] == "lab") {
    throw ApiError::bad_request("a lab session needs u_limit, the largest |feedforward| the rig may receive (input units)", "u_limit");
  }
  if (u_limit && !(*u_limit > 0)) throw ApiError::bad_request("must be > 0", "u_limit");
  p["u_limit"] = u_limit ? Json(*u_limit) : Json(nullptr);
  p["divergence_growth"] = optional_number(body, "divergence_growth", "").value_or(3.0);
  p["convergence_tolerance"] = optional_number(body, "convergence_tolerance", "").value_or(0.01);
  p["tc_inverse"] = optional_string(body, "tc_inverse", "", 10).value_or("nmpzitc");
  if (p["tc_inverse"] != "nmpzitc" && p["tc_inverse"] != "zpetc") throw ApiError::bad_request("must be nmpzitc or zpetc", "tc_inverse");
  p["we"] = optional_number(body, "we", "").value_or(1.0);
  p["wu"] = optional_number(body, "wu", "").value_or(0.0);
  p["wdu"] = optional_number(body, "wdu", "").value_or(0.0);
  // Build it once so that every rule of the core is checked now (Q support vs trial length, …).
  IlcSettings s = ilc_settings_from_json(p, T, N);
  if (s.algorithm == IlcAlgorithm::kNoilc) {
    if (!(s.noilc.we > 0)) throw ApiError::bad_request("must be > 0", "we");
    if (s.noilc.wu < 0) throw ApiError::bad_request("must be >= 0", "wu");
    if (s.noilc.wdu < 0) throw ApiError::bad_request("must be >= 0", "wdu");
  }
  return p;
}

IlcSettings ilc_settings_from_json(const Json& p, double T, Eigen::Index N) {
  IlcSettings s;
  const std::string algorithm = p.at("algorithm");
  const auto a = names::ilc_algorithms().find(algorithm);
  if (!a) throw std::invalid_argument("the stored ILC algorithm \"" + algorithm + "\" is not " + names::ilc_algorithms().joined());
  s.algorithm = *a;
  s.gamma = p.at("gamma");
  s.q = core([&] { return q_from_json(p.at("q"), T, N); }, "q.");
  s.max_iterations = p.at("max_iterations");
  s.u_limit = p.at("u_limit").is_null() ? 1e300 : p.at("u_limit").get<double>();
  s.divergence_growth = p.at("divergence_growth");
  s.convergence_tolerance = p.at("convergence_tolerance");
  s.tc_inverse = p.at("tc_inverse") == "zpetc" ? TcInverse::kZpetc : TcInverse::kNmpzitc;
  s.noilc = {p.at("we").get<double>(), p.at("wu").get<double>(), p.at("wdu").get<double>()};
  return s;
}

Json ilc_iteration_metrics(const IlcIteration& it) {
  return {{"rms", per_channel(it.rms)}, {"max", per_channel(it.max_abs)}, {"feedforward_max", it.feedforward_max_abs}};
}

IlcIteration ilc_iteration_from_record(const storage::IlcIterationRecord& r) {
  const Json m = Json::parse(r.metrics_json);
  return {r.iteration, from_per_channel(m.at("rms")), from_per_channel(m.at("max")), m.value("feedforward_max", 0.0)};
}

Json ilc_session_to_json(const storage::IlcSessionRecord& s, const std::vector<storage::IlcIterationRecord>& iterations) {
  Json history = Json::array();
  for (const auto& it : iterations) {
    Json h = Json::parse(it.metrics_json);
    h["iteration"] = it.iteration;
    h["trial_id"] = it.trial_id;
    history.push_back(h);
  }
  Json plots = {"convergence", "errors", "feedforward"};
  return {{"id", s.id},
          {"axis_id", s.axis_id},
          {"reference_id", s.reference_id},
          {"stage", s.stage},
          {"algorithm", s.algorithm},
          {"parameters", Json::parse(s.settings_json)},
          {"status", s.status},
          {"status_reason", s.status_reason},
          {"iteration", s.iteration},
          {"history", history},
          {"plots", plots},
          {"created_at", s.stamp.created_at},
          {"created_by", s.stamp.created_by},
          {"updated_at", s.updated_at}};
}

}  // namespace fftune::server
