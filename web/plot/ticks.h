#pragma once
/// @file
/// Axis tick generation and tick-label formatting (the "nice numbers" part of the plotting module).
///
/// Linear axes: major ticks at k·step inside [lo, hi] with step = m·10ⁿ, m ∈ {1, 2, 5} (plus the
/// degree and decibel families of TickRule: 45°·2ⁿ; 10, 20, 40, 50, 100 … dB), the smallest step giving at most max_ticks ticks.
/// Labels share one number of decimals per axis; a common factor ×10³ⁿ (engineering exponent) is
/// taken out when the labels would otherwise need more than 3 decimals or reach 10⁵.
/// Log axes: majors at decades (every 2nd/3rd/… decade when there are too many), minors at
/// 2…9·10ⁿ; spans of less than two decades fall back to 1-2-5·10ⁿ majors with plain labels.
/// Minus signs are U+2212 "−", exponents Unicode superscripts ("10⁻⁹").

#include <string>
#include <string_view>
#include <vector>

#include "web/plot/plot.h"

namespace fftune::plot {

struct Tick {
  double value = 0.0;
  std::string label;
};

struct TickSet {
  std::vector<Tick> major;      ///< ascending, inside [lo, hi]
  std::vector<double> minor;    ///< ascending, inside [lo, hi], none equal to a major tick
  /// Common factor taken out of the labels, e.g. "×10⁻⁶" (the axis label then reads
  /// "position (×10⁻⁶ m)"); empty if none. Linear axes only.
  std::string multiplier;
  double step = 0.0;            ///< linear major step (before the multiplier); 0 on log axes
};

/// The linear major step for [lo, hi]: the smallest candidate step (see TickRule) that gives at
/// most max_ticks (≥ 2) ticks. @throws InvalidArgument("limits") unless lo < hi, both finite.
double nice_step(double lo, double hi, int max_ticks, TickRule rule);

/// Linear ticks in [lo, hi] with nice_step; labels with one number of decimals.
/// @throws InvalidArgument("limits") unless lo < hi, both finite.
TickSet linear_ticks(double lo, double hi, int max_ticks, TickRule rule = TickRule::plain);

/// Linear ticks at the multiples of a given step (> 0) inside [lo, hi] (used with the step that
/// auto_limits chose, so that rounding the limits out does not change the step).
/// @throws InvalidArgument("limits") unless lo < hi, both finite, and step > 0.
TickSet linear_ticks_for_step(double lo, double hi, double step, TickRule rule = TickRule::plain);

/// Log10 ticks in [lo, hi]. @throws InvalidArgument("limits") unless 0 < lo < hi, both finite.
TickSet log_ticks(double lo, double hi, int max_ticks);

/// Auto limits from the data range [data_min, data_max] (finite, data_min ≤ data_max; positive on a
/// log axis). Linear: padded by the fraction `pad` of the span each side (kYPadding for y axes, 0 =
/// tight), then rounded out to the coarsest of step/2, step/4 or step/5, step/10 (degrees: 45°, 15°,
/// 5°) that adds at most 5 % of the span, so the limits are round numbers without wasting room.
/// Log: tight limits round out to k·10ⁿ; padded ones (by `pad` of the decades) to 1-2-5·10ⁿ.
/// A zero-width range is widened first.
/// @param step if not null, receives the linear major step the limits were rounded with (0 on log).
/// @throws InvalidArgument("data") on non-finite or reversed input, or non-positive log input;
///         InvalidArgument("pad") unless 0 ≤ pad ≤ 0.5.
Limits auto_limits(Scale scale, double data_min, double data_max, int max_ticks, TickRule rule, double pad,
                   double* step = nullptr);

/// Padding of auto y limits (fraction of the data span, each side).
inline constexpr double kYPadding = 0.04;
/// Padding of auto x limits when dots are drawn at the samples (else x is tight).
inline constexpr double kXMarkerPadding = 0.03;

/// TickRule::automatic resolved from the unit in the axis label ("(°)", "(deg)" → degrees, "(dB)" →
/// decibels, else plain); other rules are returned unchanged.
TickRule resolve_tick_rule(TickRule rule, std::string_view axis_label);

/// value with exactly `decimals` decimals, "−" for negatives, never "−0".
std::string format_fixed(double value, int decimals);

/// "10" followed by the exponent in Unicode superscripts, e.g. power_of_ten_label(-9) == "10⁻⁹".
std::string power_of_ten_label(int exponent);

/// Inserts a multiplier into an axis label: "position (m)" + "×10⁻³" → "position (×10⁻³ m)";
/// a label without a trailing "(unit)" gets " (×10⁻³)" appended. Empty multiplier: label unchanged.
std::string label_with_multiplier(const std::string& label, const std::string& multiplier);

}  // namespace fftune::plot
