#include <algorithm>
#include <cmath>

#include "web/plot/axis_internal.h"

namespace fftune::plot::internal {
namespace {

// Limits and, for auto linear limits, the step they were rounded with (0 otherwise).
Limits limits_for(const AxisRequest& r, int max_ticks, double& step) {
  step = 0.0;
  if (r.fixed) return *r.fixed;
  if (r.data.empty()) return r.scale == Scale::log10 ? Limits{1.0, 10.0} : Limits{0.0, 1.0};
  return auto_limits(r.scale, r.data.min, r.data.max, max_ticks, r.rule, r.pad, &step);
}

// True if neighbouring tick labels keep a gap of about one character.
bool labels_fit(const AxisModel& axis, double length_px, bool horizontal, const Style& st, TextRenderer& text) {
  const auto& major = axis.ticks.major;
  double previous_px = 0.0;
  double previous_half = 0.0;
  for (std::size_t i = 0; i < major.size(); ++i) {
    const double p = axis.to_px(major[i].value) * length_px;
    const double half = horizontal ? 0.5 * text.width(major[i].label, st.tick_font) : 0.5 * TextRenderer::height(st.tick_font);
    const double gap = horizontal ? 0.9 * st.tick_font : 0.6 * st.tick_font;
    if (i > 0 && std::abs(p - previous_px) < previous_half + half + gap) return false;
    previous_px = p;
    previous_half = half;
  }
  return true;
}

}  // namespace

AxisModel make_axis(const AxisRequest& request, double length_px, bool horizontal, const Style& st, TextRenderer& text) {
  const double per_tick = horizontal ? 6.5 * st.tick_font : 3.2 * st.tick_font;
  int max_ticks = std::clamp(static_cast<int>(std::lround(length_px / per_tick)), 2, 8);
  AxisModel axis;
  axis.scale = request.scale;
  for (;; --max_ticks) {
    double step = 0.0;
    axis.limits = limits_for(request, max_ticks, step);
    if (request.scale == Scale::log10)
      axis.ticks = log_ticks(axis.limits.min, axis.limits.max, max_ticks);
    else if (step > 0.0)  // keep the step the limits were rounded with
      axis.ticks = linear_ticks_for_step(axis.limits.min, axis.limits.max, step, request.rule);
    else
      axis.ticks = linear_ticks(axis.limits.min, axis.limits.max, max_ticks, request.rule);
    axis.px_lo = 0.0;
    axis.px_hi = 1.0;  // normalised while checking label collisions
    if (max_ticks <= 2 || labels_fit(axis, length_px, horizontal, st, text)) break;
  }
  axis.px_hi = length_px;
  return axis;
}

int widest_tick_label(const AxisModel& axis, const Style& st, TextRenderer& text) {
  int w = 0;
  for (const Tick& t : axis.ticks.major) w = std::max(w, text.width(t.label, st.tick_font));
  return w;
}

}  // namespace fftune::plot::internal
