#include "core/trajectory/fourth_order.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {
namespace {

struct Durations {
  double ts, tj, ta, tv;
};

/// Continuous-time phase durations for bounds S, J, A, V and distance D (all > 0).
Durations continuous_durations(double S, double J, double A, double V, double D) {
  Durations t{};
  t.ts = std::min({J / S, std::sqrt(A / S), std::cbrt(V / (2.0 * S)), std::pow(D / (8.0 * S), 0.25)});
  const double Je = S * t.ts;
  // t_j from the acceleration, velocity and distance bounds.
  double tj_a = A / Je - t.ts;
  double tj_v = 0.5 * (-3.0 * t.ts + std::sqrt(t.ts * t.ts + 4.0 * V / Je));
  // Distance 2 Je (ts+tj)(2ts+tj)^2 = D, increasing in tj: bisection.
  auto dist_j = [&](double tj) { return 2.0 * Je * (t.ts + tj) * (2.0 * t.ts + tj) * (2.0 * t.ts + tj); };
  double lo = 0.0, hi = std::max(1.0, t.ts);
  while (dist_j(hi) < D && std::isfinite(hi)) hi *= 2.0;  // ends: hi overflows after ~1000 doublings
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (dist_j(mid) < D ? lo : hi) = mid;
  }
  t.tj = std::max(0.0, std::min({tj_a, tj_v, lo}));
  const double Ae = Je * (t.ts + t.tj);
  const double b = 2.0 * t.ts + t.tj;
  const double c = 4.0 * t.ts + 2.0 * t.tj;
  const double ta_v = V / Ae - b;
  const double ta_d = 0.5 * (-(b + c) + std::sqrt((c - b) * (c - b) + 4.0 * D / Ae));
  t.ta = std::max(0.0, std::min(ta_v, ta_d));
  const double Ve = Ae * (b + t.ta);
  t.tv = std::max(0.0, D / Ve - (c + t.ta));
  return t;
}

int samples_for(double duration_s, double T) {
  return static_cast<int>(std::ceil(duration_s / T - 1e-9));
}

/// Unit-amplitude snap pattern of the move for the given sample counts.
std::vector<double> snap_pattern(int ns, int nj, int na, int nv) {
  std::vector<double> group;
  auto push = [&group](int count, double value) { group.insert(group.end(), static_cast<std::size_t>(count), value); };
  push(ns, 1.0);
  push(nj, 0.0);
  push(ns, -1.0);
  push(na, 0.0);
  push(ns, -1.0);
  push(nj, 0.0);
  push(ns, 1.0);
  std::vector<double> pattern = group;
  pattern.insert(pattern.end(), static_cast<std::size_t>(nv), 0.0);
  for (double s : group) pattern.push_back(-s);
  return pattern;
}

struct Chain {
  std::vector<double> s, j, a, v, x;  // length L + 1: the move and the first sample at rest
};

Chain integrate(const std::vector<double>& snap, double amplitude, double T) {
  const std::size_t L = snap.size();
  Chain c;
  c.s.assign(L + 1, 0.0);
  c.j.assign(L + 1, 0.0);
  c.a.assign(L + 1, 0.0);
  c.v.assign(L + 1, 0.0);
  c.x.assign(L + 1, 0.0);
  for (std::size_t k = 0; k < L; ++k) {
    c.s[k] = amplitude * snap[k];
    c.j[k + 1] = c.j[k] + T * c.s[k];
    c.a[k + 1] = c.a[k] + T * c.j[k];
    c.v[k + 1] = c.v[k] + T * c.a[k];
    c.x[k + 1] = c.x[k] + T * c.v[k];
  }
  // At rest after the move: the sums cancel exactly in exact arithmetic; drop rounding residue.
  c.j[L] = c.a[L] = c.v[L] = 0.0;
  return c;
}

double peak(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

namespace {

void check_bounds(const FourthOrderSpec& spec) {
  FFTUNE_CHECK_ARG(std::isfinite(spec.distance) && spec.distance != 0.0, "distance",
                   "must be finite and non-zero, got " + format_number(spec.distance));
  require_positive(spec.velocity, "velocity");
  require_positive(spec.acceleration, "acceleration");
  require_positive(spec.jerk, "jerk");
  require_positive(spec.snap, "snap");
  FFTUNE_CHECK_ARG(std::isfinite(spec.lead_in_s) && spec.lead_in_s >= 0.0, "lead_in_s", "must be finite and >= 0");
  FFTUNE_CHECK_ARG(std::isfinite(spec.dwell_s) && spec.dwell_s >= 0.0, "dwell_s", "must be finite and >= 0");
}

}  // namespace

double planned_duration_s(const FourthOrderSpec& spec) {
  check_bounds(spec);
  const Durations t = continuous_durations(spec.snap, spec.jerk, spec.acceleration, spec.velocity, std::abs(spec.distance));
  return 8.0 * t.ts + 4.0 * t.tj + 2.0 * t.ta + t.tv + spec.lead_in_s + spec.dwell_s;
}

FourthOrderProfile plan_fourth_order(const FourthOrderSpec& spec, double sample_time_s) {
  require_sample_time(sample_time_s, "sample_time_s");
  check_bounds(spec);
  const double T = sample_time_s;
  const double D = std::abs(spec.distance);
  const double sign = spec.distance > 0 ? 1.0 : -1.0;
  const Durations t = continuous_durations(spec.snap, spec.jerk, spec.acceleration, spec.velocity, D);
  const double total_s = 8.0 * t.ts + 4.0 * t.tj + 2.0 * t.ta + t.tv;
  FFTUNE_CHECK_ARG(total_s / T < kMaxGeneratedSamples, "distance",
                   "the move would take " + format_number(total_s) + " s = more than 10^7 samples at T = " + format_number(T) + " s");
  // Lead-in and dwell count too, before anything is allocated (a dwell of 1e300 s rounded to a
  // sample count is undefined behaviour).
  FFTUNE_CHECK_ARG((total_s + spec.lead_in_s + spec.dwell_s) / T < kMaxGeneratedSamples, "dwell_s",
                   "the reference would take " + format_number(total_s + spec.lead_in_s + spec.dwell_s) +
                       " s = more than 10^7 samples at T = " + format_number(T) + " s");
  int ns = std::max(1, samples_for(t.ts, T));
  int nj = samples_for(t.tj, T);
  int na = samples_for(t.ta, T);
  int nv = samples_for(t.tv, T);
  constexpr double kSlack = 1.0 + 1e-12;
  Chain chain;
  double amplitude = 0.0;
  for (int attempt = 0;; ++attempt) {
    const std::vector<double> pattern = snap_pattern(ns, nj, na, nv);
    const Chain unit = integrate(pattern, 1.0, T);
    amplitude = D / unit.x.back();
    chain = integrate(pattern, amplitude, T);
    const bool snap_ok = amplitude <= spec.snap * kSlack;
    const bool jerk_ok = peak(chain.j) <= spec.jerk * kSlack;
    const bool acc_ok = peak(chain.a) <= spec.acceleration * kSlack;
    const bool vel_ok = peak(chain.v) <= spec.velocity * kSlack;
    if (snap_ok && jerk_ok && acc_ok && vel_ok) break;
    // Each attempt lengthens one phase by a sample; within the sample-time range a few suffice
    // (the bounds hold in continuous time already).
    if (attempt > 1000) throw NumericalFailure("fourth-order planner could not meet the bounds within 1000 lengthenings");
    if (!vel_ok) ++nv;
    else if (!acc_ok) ++na;
    else if (!jerk_ok) ++nj;
    else ++ns;
  }
  const Eigen::Index lead = static_cast<Eigen::Index>(std::llround(spec.lead_in_s / T));
  const Eigen::Index dwell = static_cast<Eigen::Index>(std::llround(spec.dwell_s / T));
  const Eigen::Index L = static_cast<Eigen::Index>(chain.x.size());  // move + first sample at rest
  const Eigen::Index N = lead + L + dwell;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(N, 1), j = s, a = s, v = s, x = s;
  for (Eigen::Index k = 0; k < L; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    s(lead + k, 0) = sign * chain.s[i];
    j(lead + k, 0) = sign * chain.j[i];
    a(lead + k, 0) = sign * chain.a[i];
    v(lead + k, 0) = sign * chain.v[i];
    x(lead + k, 0) = sign * chain.x[i];
  }
  x.bottomRows(dwell).setConstant(sign * chain.x.back());
  FourthOrderProfile profile{
      Reference{Signal(x, T), Signal(v, T), Signal(a, T), Signal(j, T), Signal(s, T)},
      ns, nj, na, nv, amplitude, peak(chain.v), peak(chain.a), peak(chain.j), lead, lead + L - 1};
  return profile;
}

}  // namespace fftune
