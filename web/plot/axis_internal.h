#pragma once
// One axis of a panel: its limits, its ticks, and the data → pixel mapping.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "web/plot/plot.h"
#include "web/plot/style_internal.h"
#include "web/plot/text_internal.h"
#include "web/plot/ticks.h"

namespace fftune::plot::internal {

// Largest magnitude taken as data; beyond it a value is a gap like NaN (spans must stay finite).
inline constexpr double kMaxMagnitude = 1e300;

// Range of the finite data values that can appear on an axis of the given scale (≤ 0 is not
// representable on a log axis and is skipped, like NaN).
struct Extent {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();

  void add(double v, Scale scale) {
    if (!(std::abs(v) <= kMaxMagnitude) || (scale == Scale::log10 && v <= 0.0)) return;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  void add(const Extent& other) {
    min = std::min(min, other.min);
    max = std::max(max, other.max);
  }
  bool empty() const { return !(min <= max); }
};

struct AxisModel {
  Scale scale = Scale::linear;
  Limits limits;
  TickSet ticks;
  double px_lo = 0.0;  // pixel coordinate of limits.min
  double px_hi = 1.0;  // pixel coordinate of limits.max

  // Pixel coordinate of a data value (may lie outside the plot); NaN if not representable.
  double to_px(double v) const {
    double t = 0.0;
    if (scale == Scale::log10) {
      if (!(v > 0.0)) return std::numeric_limits<double>::quiet_NaN();
      t = (std::log10(v) - std::log10(limits.min)) / (std::log10(limits.max) - std::log10(limits.min));
    } else {
      t = (v - limits.min) / (limits.max - limits.min);
    }
    return px_lo + t * (px_hi - px_lo);
  }
  // Data value at a pixel coordinate.
  double from_px(double p) const {
    const double t = (p - px_lo) / (px_hi - px_lo);
    if (scale == Scale::log10)
      return std::pow(10.0, std::log10(limits.min) + t * (std::log10(limits.max) - std::log10(limits.min)));
    return limits.min + t * (limits.max - limits.min);
  }
};

struct AxisRequest {
  Scale scale = Scale::linear;
  TickRule rule = TickRule::plain;     // resolved (not automatic)
  std::optional<Limits> fixed;         // user limits, already validated
  Extent data;
  double pad = 0.0;                    // fraction of the span added each side (0 = tight)
};

// Limits and ticks for an axis `length_px` long, with as many ticks (≤ 8) as fit without tick
// labels colliding. The pixel mapping is left at [0, length_px]; callers set px_lo/px_hi.
AxisModel make_axis(const AxisRequest& request, double length_px, bool horizontal, const Style& style,
                    TextRenderer& text);

// Widest major tick label of the axis, in px.
int widest_tick_label(const AxisModel& axis, const Style& style, TextRenderer& text);

}  // namespace fftune::plot::internal
