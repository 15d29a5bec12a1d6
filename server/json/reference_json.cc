#include "server/json/reference_json.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/trajectory/fourth_order.h"
#include "core/trajectory/star.h"
#include "core/trajectory/triangle.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

const char* const kDerivativeNames[5] = {"position", "velocity", "acceleration", "jerk", "snap"};

void check_length(double duration_s, double T, const InputLimits& limits, const std::string& field) {
  const double samples = duration_s / T;
  if (!(samples <= static_cast<double>(limits.max_samples))) {
    throw ApiError::bad_request("the reference would have about " + format_number(samples) + " samples; the limit is " +
                                    std::to_string(limits.max_samples),
                                field);
  }
}

template <typename F>
auto core_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InvalidArgument& e) {
    throw ApiError::bad_request(e.reason(), e.field());
  }
}

double nonnegative(const Json& body, const char* key, double fallback) {
  const double v = optional_number(body, key, "").value_or(fallback);
  if (v < 0.0) throw ApiError::bad_request("must be >= 0", key);
  return v;
}

}  // namespace

storage::NewReference new_reference_from_json(const Json& body, const InputLimits& limits) {
  storage::NewReference out;
  out.name = require_string(body, "name", "", 200);
  out.kind = require_string(body, "kind", "", 20);
  const double T = require_sample_time(body, "sample_time", "");
  out.sample_time_s = T;
  Json params = {{"sample_time", T}};
  Reference ref = [&]() -> Reference {
    if (out.kind == "fourth_order") {
      require_known_fields(body, {"name", "kind", "sample_time", "distance", "velocity", "acceleration", "jerk", "snap", "lead_in", "dwell"}, "");
      FourthOrderSpec s{require_number(body, "distance", ""),
                        require_positive_number(body, "velocity", ""),
                        require_positive_number(body, "acceleration", ""),
                        require_positive_number(body, "jerk", ""),
                        require_positive_number(body, "snap", ""),
                        nonnegative(body, "lead_in", 0.0),
                        nonnegative(body, "dwell", 0.0)};
      check_length(core_call([&] { return planned_duration_s(s); }) + 16 * T, T, limits, "distance");
      params.update({{"distance", s.distance}, {"velocity", s.velocity}, {"acceleration", s.acceleration}, {"jerk", s.jerk},
                     {"snap", s.snap}, {"lead_in", s.lead_in_s}, {"dwell", s.dwell_s}});
      return core_call([&] { return plan_fourth_order(s, T).reference; });
    }
    if (out.kind == "triangle") {
      require_known_fields(body, {"name", "kind", "sample_time", "period", "amplitude", "periods", "delay", "dwell"}, "");
      TriangleSpec s{require_positive_number(body, "period", ""), require_number(body, "amplitude", ""),
                     static_cast<int>(optional_integer(body, "periods", "", 1, 100000).value_or(1)),
                     nonnegative(body, "delay", 0.0), nonnegative(body, "dwell", 0.0)};
      check_length(s.periods * s.period_s + s.delay_s + s.dwell_s, T, limits, "periods");
      params.update({{"period", s.period_s}, {"amplitude", s.amplitude}, {"periods", s.periods}, {"delay", s.delay_s},
                     {"dwell", s.dwell_s}});
      return core_call([&] {
        Reference r = triangle_reference(s, T);
        return r;
      });
    }
    if (out.kind == "star") {
      require_known_fields(body, {"name", "kind", "sample_time", "points", "outer_radius", "inner_ratio", "speed", "inner_acceleration", "lead_in", "dwell"}, "");
      StarSpec s;
      s.points = static_cast<int>(optional_integer(body, "points", "", 3, 64).value_or(s.points));
      s.outer_radius_m = optional_number(body, "outer_radius", "").value_or(s.outer_radius_m);
      s.inner_radius_ratio = optional_number(body, "inner_ratio", "").value_or(s.inner_radius_ratio);
      s.speed_m_s = optional_number(body, "speed", "").value_or(s.speed_m_s);
      s.inner_acceleration_m_s2 = optional_number(body, "inner_acceleration", "").value_or(s.inner_acceleration_m_s2);
      s.lead_in_s = nonnegative(body, "lead_in", s.lead_in_s);
      s.dwell_s = nonnegative(body, "dwell", s.dwell_s);
      if (s.speed_m_s > 0 && s.outer_radius_m > 0) {
        check_length(4.0 * s.points * s.outer_radius_m / s.speed_m_s + s.lead_in_s + s.dwell_s, T, limits, "outer_radius");
      }
      params.update({{"points", s.points}, {"outer_radius", s.outer_radius_m}, {"inner_ratio", s.inner_radius_ratio},
                     {"speed", s.speed_m_s}, {"inner_acceleration", s.inner_acceleration_m_s2}, {"lead_in", s.lead_in_s},
                     {"dwell", s.dwell_s}});
      return core_call([&] { return star_reference(s, T); });
    }
    if (out.kind == "samples") {
      require_known_fields(body, {"name", "kind", "sample_time", "position"}, "");
      const Eigen::MatrixXd p = as_channels(require_field(body, "position", ""), "position", limits);
      return core_call([&] { return reference_from_samples(p, T); });
    }
    throw ApiError::bad_request("unknown kind '" + out.kind + "'; known: fourth_order, triangle, star, samples", "kind");
  }();
  if (ref.length() > limits.max_samples) {
    throw ApiError::bad_request("the reference has " + std::to_string(ref.length()) + " samples; the limit is " +
                                    std::to_string(limits.max_samples),
                                "kind");
  }
  params["length"] = ref.length();
  params["channels"] = ref.channels();
  out.params_json = dump(params);
  for (int order = 0; order <= 4; ++order) out.signals.push_back({kDerivativeNames[order], ref.derivative(order)});
  return out;
}

void require_reference_fits(const storage::ReferenceRecord& r, const storage::AxisRecord& axis, const std::string& field) {
  if (std::abs(r.sample_time_s - axis.sample_time_s) > 1e-12 * axis.sample_time_s) {
    throw ApiError::bad_request("reference " + std::to_string(r.id) + " has sample time " + format_number(r.sample_time_s) +
                                    " s, the axis " + format_number(axis.sample_time_s) + " s",
                                field);
  }
  if (r.channels > axis.outputs) {
    throw ApiError::bad_request("reference " + std::to_string(r.id) + " has " + std::to_string(r.channels) + " channels but the axis " +
                                    std::to_string(axis.outputs) + " outputs",
                                field);
  }
}

Reference reference_from_record(const storage::ReferenceRecord& record) {
  auto find = [&](const char* name) -> const Signal& {
    for (const auto& s : record.signals) {
      if (s.name == name) return s.signal;
    }
    throw std::runtime_error(std::string("stored reference lacks its ") + name + " signal");
  };
  return Reference{find("position"), find("velocity"), find("acceleration"), find("jerk"), find("snap")};
}

Json reference_to_json(const storage::ReferenceRecord& r) {
  return {{"id", r.id},
          {"name", r.name},
          {"kind", r.kind},
          {"sample_time", r.sample_time_s},
          {"length", r.length},
          {"channels", r.channels},
          {"duration_s", static_cast<double>(r.length) * r.sample_time_s},
          {"params", Json::parse(r.params_json)},
          {"created_at", r.stamp.created_at},
          {"created_by", r.stamp.created_by}};
}

Json reference_signals_to_json(const storage::ReferenceRecord& record) {
  const Reference ref = reference_from_record(record);
  Json out = {{"sample_time", record.sample_time_s}, {"length", ref.length()}, {"channels", ref.channels()}};
  for (int order = 0; order <= 4; ++order) out[kDerivativeNames[order]] = channels_to_json(ref.derivative(order).samples());
  return out;
}

}  // namespace fftune::server
