#include "core/ilc/rest_needs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/interconnect.h"
#include "core/lti/loop_analysis.h"

namespace fftune {

Eigen::Index rest_samples(const Reference& r, bool at_end) {
  const Eigen::Index N = r.length();
  double scale = 0.0;
  for (int o = 1; o <= 4; ++o) scale = std::max(scale, r.derivative(o).samples().cwiseAbs().maxCoeff());
  const double tiny = 1e-12 * scale;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Index k = at_end ? N - 1 - i : i;
    bool still = true;
    for (int o = 1; o <= 4 && still; ++o) still = r.derivative(o).samples().row(k).cwiseAbs().maxCoeff() <= tiny;
    if (!still) break;
    ++count;
  }
  return count;
}

RestNeeds loop_rest_needs(const AxisModel& axis, int extra_lead) {
  FFTUNE_CHECK_ARG(axis.plant.is_siso(), "plant", "the rest a trial needs is computed for SISO loops");
  const double T = axis.sample_time_s;
  const StateSpace tc = loop_systems(axis.plant, axis.feedback).complementary;
  const CancellableInverse inv = cancellable_inverse(tc);
  double nearest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < inv.uncancelled_zeros.size(); ++i) {
    const double r = std::abs(inv.uncancelled_zeros(i));
    if (r > 1.0 + 1e-6) nearest = std::min(nearest, r);
  }
  RestNeeds n;
  n.relative_degree = inv.relative_degree;
  n.nmp_preview = std::isfinite(nearest) ? static_cast<Eigen::Index>(std::ceil(std::log(1e3) / std::log(nearest))) : 0;
  const LoopAnalysis loop = analyze_loop(axis.plant, axis.feedback, std::min(0.1, 0.01 / T), 0.0, 2000);
  n.crossover_hz = loop.channels.empty() ? std::numeric_limits<double>::quiet_NaN() : loop.channels.front().crossover_hz();
  const Eigen::Index settle =
      std::isfinite(n.crossover_hz) && n.crossover_hz > 0.0 ? static_cast<Eigen::Index>(std::ceil(10.0 / (2.0 * std::numbers::pi * n.crossover_hz * T))) : 0;
  n.lead_in_needed = n.relative_degree + n.nmp_preview + std::max(extra_lead, 0) + 2;
  n.dwell_needed = n.relative_degree + settle + n.nmp_preview;
  return n;
}

RestNeeds rest_needs(RestNeeds n, const Reference& reference) {
  const Eigen::Index cap = std::max<Eigen::Index>(reference.length() / 4, 8);
  n.lead_in_needed = std::min(cap, n.lead_in_needed);
  n.dwell_needed = std::min(cap, n.dwell_needed);
  n.lead_in_present = rest_samples(reference, false);
  n.dwell_present = rest_samples(reference, true);
  return n;
}

RestNeeds rest_needs(const AxisModel& axis, const Reference& reference, int extra_lead) {
  return rest_needs(loop_rest_needs(axis, extra_lead), reference);
}

std::string RestNeeds::describe(double T) const {
  if (lead_in_missing() == 0 && dwell_missing() == 0) return "";
  const auto ms = [&](Eigen::Index k) { return format_number(1e3 * static_cast<double>(k) * T) + " ms"; };
  std::string s = "the reference has " + std::to_string(lead_in_present) + " samples at rest before the move and " +
                  std::to_string(dwell_present) + " after it; the loop needs " + std::to_string(lead_in_needed) + " before (" + ms(lead_in_needed) +
                  ": T_c's relative degree " + std::to_string(relative_degree) + ", the preview of its non-minimum-phase zeros " +
                  std::to_string(nmp_preview) + ") and " + std::to_string(dwell_needed) + " after (" + ms(dwell_needed) +
                  ": ten time constants of its " + format_number(crossover_hz) + " Hz crossover)";
  return s;
}

Reference padded_reference(const Reference& r, Eigen::Index lead_in, Eigen::Index dwell) {
  FFTUNE_CHECK_ARG(lead_in >= 0 && dwell >= 0, "padding", "must be >= 0");
  if (lead_in == 0 && dwell == 0) return r;
  const Eigen::Index N = r.length(), M = N + lead_in + dwell, c = r.channels();
  const double T = r.sample_time_s();
  Eigen::MatrixXd x(M, c);
  x.topRows(lead_in) = r.position.samples().row(0).replicate(lead_in, 1);
  x.middleRows(lead_in, N) = r.position.samples();
  x.bottomRows(dwell) = r.position.samples().row(N - 1).replicate(dwell, 1);
  auto padded = [&](const Signal& d) {
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(M, c);
    y.middleRows(lead_in, N) = d.samples();
    return Signal(std::move(y), T);
  };
  return Reference{Signal(std::move(x), T), padded(r.velocity), padded(r.acceleration), padded(r.jerk), padded(r.snap)};
}

}  // namespace fftune
