#include "core/trajectory/star.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {
namespace {

using Vec2 = Eigen::Vector2d;

struct Segment {
  bool arc;
  Vec2 start;      // start point
  Vec2 direction;  // line: unit direction
  Vec2 center;     // arc: centre
  double sigma;    // arc: +1 counter-clockwise, −1 clockwise
  double radius;   // arc radius
  double length;
};

Vec2 rotate(const Vec2& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

Vec2 point_on(const Segment& seg, double l) {
  if (!seg.arc) return seg.start + l * seg.direction;
  return seg.center + rotate(seg.start - seg.center, seg.sigma * l / seg.radius);
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

Reference star_reference(const StarSpec& spec, double sample_time_s) {
  require_sample_time(sample_time_s, "sample_time_s");
  FFTUNE_CHECK_ARG(spec.points >= 3 && spec.points <= 64, "points", "must be between 3 and 64");
  require_positive(spec.outer_radius_m, "outer_radius_m");
  FFTUNE_CHECK_ARG(std::isfinite(spec.inner_radius_ratio) && spec.inner_radius_ratio > 0.0 && spec.inner_radius_ratio < 1.0,
                   "inner_radius_ratio", "must be in (0, 1)");
  require_positive(spec.speed_m_s, "speed_m_s");
  require_positive(spec.inner_acceleration_m_s2, "inner_acceleration_m_s2");
  FFTUNE_CHECK_ARG(std::isfinite(spec.lead_in_s) && spec.lead_in_s >= 0.0, "lead_in_s", "must be finite and >= 0");
  FFTUNE_CHECK_ARG(std::isfinite(spec.dwell_s) && spec.dwell_s >= 0.0, "dwell_s", "must be finite and >= 0");
  const int P = spec.points;
  const double Ro = spec.outer_radius_m;
  const double Ri = Ro * spec.inner_radius_ratio;
  const double pi = std::numbers::pi;
  auto outer = [&](int k) {
    const double a = pi / 2 + 2 * pi * k / P;
    return Vec2(Ro * std::cos(a), Ro * std::sin(a));
  };
  auto inner = [&](int k) {
    const double a = pi / 2 + 2 * pi * k / P + pi / P;
    return Vec2(Ri * std::cos(a), Ri * std::sin(a));
  };
  // Vertex sequence: I0, O1, I1, O2, …, O0 (= O_P), I0.
  std::vector<Vec2> vertices;
  std::vector<bool> is_inner;
  vertices.push_back(inner(0));
  is_inner.push_back(true);
  for (int k = 1; k <= P; ++k) {
    vertices.push_back(outer(k % P));
    is_inner.push_back(false);
    vertices.push_back(inner(k % P));
    is_inner.push_back(true);
  }
  const double R = spec.speed_m_s * spec.speed_m_s / spec.inner_acceleration_m_s2;
  std::vector<Segment> segments;
  Vec2 cursor = vertices.front();
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    const Vec2 target = vertices[i];
    const bool last = i + 1 == vertices.size();
    const Vec2 u1 = (target - vertices[i - 1]).normalized();
    if (is_inner[i] && !last) {
      const Vec2 u2 = (vertices[i + 1] - target).normalized();
      const double phi = std::acos(std::clamp(u1.dot(u2), -1.0, 1.0));
      const double tl = R * std::tan(phi / 2);
      const double available = std::min((target - vertices[i - 1]).norm(), (vertices[i + 1] - target).norm());
      FFTUNE_CHECK_ARG(tl < 0.5 * available, "inner_acceleration_m_s2",
                       "the inner-corner arc (radius " + format_number(R) + " m) does not fit on legs of " +
                           format_number(available) + " m; raise the acceleration or the radius");
      const Vec2 p1 = target - tl * u1;
      const Vec2 p2 = target + tl * u2;
      segments.push_back({false, cursor, u1, Vec2::Zero(), 0.0, 0.0, (p1 - cursor).norm()});
      const double sigma = cross(u1, u2) > 0 ? 1.0 : -1.0;
      const Vec2 normal = sigma * Vec2(-u1.y(), u1.x());
      segments.push_back({true, p1, Vec2::Zero(), p1 + R * normal, sigma, R, R * phi});
      cursor = p2;
    } else {
      segments.push_back({false, cursor, u1, Vec2::Zero(), 0.0, 0.0, (target - cursor).norm()});
      cursor = target;
    }
  }
  double S = 0.0;
  for (const auto& seg : segments) S += seg.length;
  const double v = spec.speed_m_s;
  const double a = spec.inner_acceleration_m_s2;
  const double ramp_distance = v * v / (2 * a);
  FFTUNE_CHECK_ARG(S > 2 * ramp_distance, "speed_m_s", "the path is too short to reach the speed");
  const double ramp_time = v / a;
  const double motion_time = S / v + ramp_time;
  auto arc_length_at = [&](double t) {
    if (t <= 0) return 0.0;
    if (t >= motion_time) return S;
    if (t < ramp_time) return 0.5 * a * t * t;
    if (t > motion_time - ramp_time) {
      const double r = motion_time - t;
      return S - 0.5 * a * r * r;
    }
    return ramp_distance + v * (t - ramp_time);
  };
  const double T = sample_time_s;
  const double total = spec.lead_in_s + motion_time + spec.dwell_s;
  FFTUNE_CHECK_ARG(total / T < 1e7, "speed_m_s", "the reference would exceed 10^7 samples");
  const Eigen::Index N = static_cast<Eigen::Index>(std::ceil(total / T)) + 1;
  Eigen::MatrixXd xy(N, 2);
  const Vec2 origin = vertices.front();
  for (Eigen::Index k = 0; k < N; ++k) {
    double s = arc_length_at(static_cast<double>(k) * T - spec.lead_in_s);
    std::size_t i = 0;
    while (i + 1 < segments.size() && s > segments[i].length) {
      s -= segments[i].length;
      ++i;
    }
    const Vec2 p = point_on(segments[i], std::min(s, segments[i].length)) - origin;
    xy(k, 0) = p.x();
    xy(k, 1) = p.y();
  }
  return reference_from_samples(xy, T);
}

}  // namespace fftune
