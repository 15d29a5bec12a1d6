#pragma once
/// @file
/// fftune::plot — the one plotting module every fftune figure goes through.
///
/// A figure is a plain value (Figure → Panel → Series/Band/Marker/Rectangle/HeatMap) that is rendered
/// off-screen with OpenCV into a cv::Mat or a PNG. There is no global state: render() and render_png()
/// may be called concurrently from any number of threads (the FreeType text renderer is per thread).
///
/// Conventions (docs/plotting.md has the long form):
///  - Axis labels carry their unit in parentheses: "frequency (Hz)", "error (µm)", "magnitude (dB)",
///    "phase (°)". The unit also selects tick rules: "(°)"/"(deg)" gives ticks at multiples of 45°/90°,
///    "(dB)" gives 10/20 dB steps (TickRule::automatic).
///  - The same method has the same colour in every plot: set Series::color = method_color("ilc").
///  - Log axes have major ticks at decades labelled as powers of ten (plain numbers for small spans)
///    and minor ticks at 2…9; data ≤ 0 on a log axis is skipped like NaN.
///  - Non-finite samples (NaN, ±Inf) are gaps in a line, never a crash.
///  - Long series are reduced per pixel column (first/min/max/last) before drawing, which keeps
///    the picture identical, spikes included (web/plot/decimate.h).
///
/// Data are Eigen::VectorXd (1-D) and Eigen::MatrixXd (heat maps) throughout.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fftune::plot {

/// An sRGB colour, 8 bits per channel (converted to OpenCV's BGR order only inside the renderer).
struct Color {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend constexpr bool operator==(const Color&, const Color&) = default;
};

/// Colour from a 0xRRGGBB literal, e.g. rgb(0x1F77B4).
constexpr Color rgb(std::uint32_t hex) {
  return Color{static_cast<std::uint8_t>((hex >> 16) & 0xFFu), static_cast<std::uint8_t>((hex >> 8) & 0xFFu),
               static_cast<std::uint8_t>(hex & 0xFFu)};
}

/// Axis scale: data value v is placed at t = (v − lo)/(hi − lo) (linear) or
/// t = (log10 v − log10 lo)/(log10 hi − log10 lo) (log10) along the axis.
enum class Scale { linear, log10 };

enum class LineStyle { solid, dashed, dotted };

/// How major tick steps are chosen on a linear axis.
///  - plain: 1-2-5 × 10ⁿ steps ("nice numbers"), about 4…8 ticks;
///  - degrees: multiples of 45° (45, 90, 180, …) when the span is ≥ 90°, else 1-2-5/15/30;
///  - decibels: 10, 20, 40, 100 dB steps when the span is ≥ 30 dB, else 1-2-5;
///  - integer: 1-2-5 × 10ⁿ steps of at least 1 (counts: iterations, tasks);
///  - automatic: degrees if the label's unit is "(°)" or "(deg)", decibels if it is "(dB)", else plain.
/// Log axes ignore the rule (decades).
enum class TickRule { automatic, plain, degrees, decibels, integer };

/// Where a panel's legend goes. automatic chooses the inside position that covers the fewest data
/// pixels (preference on ties: upper right, upper left, lower left, lower right, upper centre, lower
/// centre; covering under 0.3 % of the box counts as free) and moves the legend outside when every
/// position would cover data. outside_below is a row under the panel's x labels — except for the
/// upper panels of a shared-x stack, where it sits right above the plot area (under the panel would
/// read as belonging to the next panel). Only labelled series and bands get entries.
enum class LegendPlacement {
  automatic,
  upper_right,
  upper_left,
  lower_left,
  lower_right,
  upper_center,
  lower_center,
  outside_below,
  hidden
};

/// Perceptually uniform colour maps (matplotlib's tables, as shipped by OpenCV's applyColorMap).
enum class ColorMap { viridis, magma, inferno, cividis };

/// A closed interval [min, max] of data values; min < max is required where it is used.
struct Limits {
  double min = 0.0;
  double max = 1.0;
};

/// A line (optionally with dots at the samples) through the points (x[k], y[k]).
/// A non-finite x[k] or y[k] (or ≤ 0 on a log axis, or |v| > 1e300) breaks the line: a gap, not a
/// jump; a lone finite sample between gaps is drawn as a dot. Long series are decimated per pixel
/// column without changing the picture (decimate.h).
struct Series {
  std::string label;                 ///< legend text; empty = no legend entry
  Eigen::VectorXd x;                 ///< abscissa, same length as y
  Eigen::VectorXd y;                 ///< ordinate
  std::optional<Color> color;        ///< unset: the panel's next palette colour (palette_color)
  LineStyle style = LineStyle::solid;
  double line_width = 1.5;           ///< in px at 1000×600; scaled with the figure size; > 0
  bool markers = false;              ///< dots at the samples
};

/// A filled region between lower[k] and upper[k] over x[k] (e.g. moving average ± moving standard
/// deviation), drawn under the series with the given opacity.
struct Band {
  std::string label;                 ///< legend text; empty = no legend entry
  Eigen::VectorXd x;
  Eigen::VectorXd lower;             ///< same length as x
  Eigen::VectorXd upper;             ///< same length as x
  std::optional<Color> color;        ///< unset: the i-th colourless band takes the i-th palette colour
  double alpha = 0.25;               ///< opacity in [0, 1]
};

enum class Orientation { vertical, horizontal };

/// A reference line across the whole panel at x = value (vertical) or y = value (horizontal),
/// with an optional label drawn next to it (e.g. "crossover 176 Hz"). Markers count for auto limits.
struct Marker {
  Orientation orientation = Orientation::vertical;
  double value = 0.0;
  std::string label;
  Color color = rgb(0x404040);
  LineStyle style = LineStyle::dashed;
  double line_width = 1.0;           ///< in px at 1000×600; > 0
};

/// A rectangle outline in data coordinates, e.g. an α-segment on a Wigner–Ville map.
struct Rectangle {
  Limits x;                          ///< x.min < x.max
  Limits y;                          ///< y.min < y.max
  std::string label;                 ///< drawn inside the upper-left corner
  std::optional<Color> color;        ///< unset: white over a heat map, black otherwise
  LineStyle style = LineStyle::solid;
  double line_width = 1.5;
};

/// A map of values on a regular grid, drawn under everything else in the panel, with a colour bar
/// to the right of the plot area.
///
/// | field  | size                 | meaning |
/// |--------|----------------------|---------|
/// | values | n_y × n_x (rows × cols) | values(i, j) covers x ∈ x_range.min + [j, j+1)·Δx, y ∈ y_range.min + [i, i+1)·Δy; row 0 is at the bottom |
///
/// Δx = (x_range.max − x_range.min)/n_x, Δy likewise. The panel's auto limits are the grid's ranges
/// (no padding). NaN cells are drawn light grey.
struct HeatMap {
  Eigen::MatrixXd values;
  Limits x_range;
  Limits y_range;
  ColorMap color_map = ColorMap::viridis;
  bool log_color = false;               ///< colour by log10(value); cells ≤ 0 get the lowest colour
  std::optional<Limits> color_limits;   ///< unset: min/max of the finite (and, if log, positive) values
  std::string color_label;              ///< colour-bar label with its unit, e.g. "|W| (dB)"
};

/// One plot area with its axes. Draw order: heat map, grid, bands, series, markers, rectangles, legend.
struct Panel {
  std::string title;
  std::string x_label;                  ///< with unit, e.g. "time (s)"
  std::string y_label;                  ///< with unit, e.g. "error (µm)"
  Scale x_scale = Scale::linear;
  Scale y_scale = Scale::linear;
  TickRule x_ticks = TickRule::automatic;
  TickRule y_ticks = TickRule::automatic;
  /// Unset: from the data (series, bands, markers, rectangles, heat map). y gets 4 % padding, x is
  /// tight (padded only if a series draws dots at its samples, which would be cut at the frame);
  /// linear limits are then rounded out to a fraction of the tick step (see auto_limits in ticks.h),
  /// log limits to k·10ⁿ (tight) or 1-2-5·10ⁿ (padded). A heat map makes both axes tight.
  /// With fixed x limits, auto y limits fit the data visible inside them.
  std::optional<Limits> x_limits;
  std::optional<Limits> y_limits;
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<Marker> markers;
  std::vector<Rectangle> rectangles;
  std::optional<HeatMap> heat_map;
  LegendPlacement legend = LegendPlacement::automatic;
  bool grid = true;                     ///< light grid at the major ticks (and minor ticks of log axes); none over a heat map
};

/// Smallest and largest accepted Figure::width_px / height_px.
inline constexpr int kMinFigureSizePx = 200;
inline constexpr int kMaxFigureSizePx = 4000;

/// A figure: panels stacked vertically (e.g. a Bode plot = magnitude over phase, share_x = true).
/// Fonts and line widths scale with the figure size (reference 1000×600), with a floor so that
/// thumbnails stay readable.
struct Figure {
  int width_px = 1000;                  ///< in [kMinFigureSizePx, kMaxFigureSizePx]
  int height_px = 600;                  ///< in [kMinFigureSizePx, kMaxFigureSizePx]
  std::string title;
  std::vector<Panel> panels;            ///< at least one
  std::vector<double> height_ratios;    ///< empty = equal; else one positive finite value per panel
  /// All panels use one x axis (same scale required; limits from the first panel that sets them,
  /// else from all panels' data); tick labels and the x label appear on the bottom panel only.
  bool share_x = false;
};

/// Where things ended up in the rendered image (pixel coordinates, origin top-left). The plot
/// area's frame lines lie on its boundary: x = limits.min at column plot_area.x and x = limits.max at
/// column plot_area.x + plot_area.width (likewise y, with limits.max at the top row plot_area.y).
struct PanelLayout {
  cv::Rect plot_area;
  Limits x_limits;
  Limits y_limits;
  std::optional<cv::Rect> color_bar;    ///< gradient rectangle (lowest colour at the bottom)
  std::optional<cv::Rect> legend;       ///< the boxed legend inside the plot area, if it went there
};

struct FigureLayout {
  std::vector<PanelLayout> panels;      ///< one per Figure::panels entry
};

/// Renders the figure into a new 8-bit BGR image of height_px × width_px.
/// Thread-safe. Deterministic: the same figure gives the same pixels on any thread.
/// @param layout if not null, receives the geometry of each panel (for tests and image maps).
/// @throws fftune::InvalidArgument (a std::invalid_argument) naming the field, e.g. "width_px",
///         "height_ratios", "panels[1].series[0].y", with the offending value in the message.
cv::Mat render(const Figure& figure, FigureLayout* layout = nullptr);

/// render() encoded as PNG (cv::imencode). Thread-safe; same exceptions as render().
std::vector<unsigned char> render_png(const Figure& figure);

/// The data of the figure exactly as plotted (display units, as the axis labels state), as CSV
/// in long form: panel,x_label,y_label,series,x,y,value — one row per finite sample of each
/// series; a band as two series "<label> (lower)" and "<label> (upper)"; a heat map's cells as
/// series "heat map" with the cell centre in x, y and the cell in value (colour_label names it;
/// maps of more than 100 000 cells as means over f × f blocks, said in the name);
/// markers as series "marker: <label>" with x or y set. Gaps (non-finite samples) are left out.
/// Text fields are quoted where needed. Unlabelled series are named "series <i>".
std::string figure_csv(const Figure& figure);

/// The fixed colour of a method or signal name, so that the same method looks the same in every
/// figure. Known names (case-insensitive): reference, feedback, no_feedforward, basis (acc, jerk,
/// snap), basis+ilc, basis+deltaf (deltaf), ilc, zpetc, zmetc, nmpzitc, noilc, iv, mdi, ltv, lti,
/// plant, controller, loop, sensitivity, complementary. Names that appear together in one figure
/// (the `compare` methods; the `pipeline` stages; the loop transfer functions; feedback/lti/ltv)
/// have distinct colours. Any other name gets a stable hashed palette colour (FNV-1a; the same in
/// every process and build). Colours are Tableau 10 (matplotlib "tab10") plus black.
Color method_color(std::string_view method);

/// The default series colour cycle (Tableau 10: blue, orange, green, red, purple, brown, pink, grey,
/// olive, cyan); index taken modulo 10.
Color palette_color(std::size_t index);

/// Colour of the map at t ∈ [0, 1] (clamped; NaN gives the lowest colour), from a 256-entry table.
Color colormap_color(ColorMap map, double t);

}  // namespace fftune::plot
