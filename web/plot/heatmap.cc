#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "web/plot/heatmap_internal.h"
#include "web/plot/raster_internal.h"

namespace fftune::plot::internal {
namespace {

const cv::Vec3b kNoValue(235, 235, 235);  // NaN cells: light grey, distinct from every map end

cv::Vec3b bgr8(Color c) { return {c.b, c.g, c.r}; }

// Position of a value in the colour range, t ∈ [0, 1] (clamped), NaN for NaN.
double color_position(double v, const Limits& range, bool log) {
  if (std::isnan(v)) return v;
  double t = 0.0;
  if (log)
    t = v > 0.0 ? (std::log10(v) - std::log10(range.min)) / (std::log10(range.max) - std::log10(range.min)) : 0.0;
  else
    t = (v - range.min) / (range.max - range.min);
  return std::clamp(t, 0.0, 1.0);
}

// For each pixel centre along one axis: the cell index, or −1 outside the grid.
std::vector<int> cell_index(const AxisModel& axis, int first_px, int count, double lo, double hi, long cells) {
  std::vector<int> idx(static_cast<std::size_t>(std::max(count, 0)), -1);
  for (int k = 0; k < count; ++k) {
    const double v = axis.from_px(first_px + k);
    const double u = (v - lo) / (hi - lo) * static_cast<double>(cells);
    if (u >= 0.0 && u < static_cast<double>(cells)) idx[static_cast<std::size_t>(k)] = static_cast<int>(u);
  }
  return idx;
}

}  // namespace

Limits heat_map_color_range(const HeatMap& map) {
  if (map.color_limits) return *map.color_limits;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (Eigen::Index j = 0; j < map.values.cols(); ++j)
    for (Eigen::Index i = 0; i < map.values.rows(); ++i) {
      const double v = map.values(i, j);
      if (!std::isfinite(v) || (map.log_color && v <= 0.0)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) return map.log_color ? Limits{1.0, 10.0} : Limits{0.0, 1.0};
  if (lo == hi) return map.log_color ? Limits{lo / 10.0, hi * 10.0} : Limits{lo - 1.0, hi + 1.0};
  return {lo, hi};
}

void draw_heat_map(cv::Mat& img, const HeatMap& map, const Limits& range, const PanelGeometry& geo) {
  const long rows = map.values.rows();
  const long cols = map.values.cols();
  if (rows == 0 || cols == 0) return;
  // Colour of each cell once, then a nearest-cell lookup per pixel of the plot interior.
  std::vector<cv::Vec3b> cell(static_cast<std::size_t>(rows * cols));
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) {
      const double t = color_position(map.values(i, j), range, map.log_color);
      cell[static_cast<std::size_t>(i * cols + j)] = std::isnan(t) ? kNoValue : bgr8(colormap_color(map.color_map, t));
    }
  const cv::Rect inner(geo.plot.x + 1, geo.plot.y + 1, geo.plot.width - 1, geo.plot.height - 1);
  const std::vector<int> col_of = cell_index(geo.x, inner.x, inner.width, map.x_range.min, map.x_range.max, cols);
  const std::vector<int> row_of = cell_index(geo.y, inner.y, inner.height, map.y_range.min, map.y_range.max, rows);
  for (int r = 0; r < inner.height; ++r) {
    const int i = row_of[static_cast<std::size_t>(r)];
    if (i < 0) continue;
    auto* line = img.ptr<cv::Vec3b>(inner.y + r);
    for (int c = 0; c < inner.width; ++c) {
      const int j = col_of[static_cast<std::size_t>(c)];
      if (j >= 0) line[inner.x + c] = cell[static_cast<std::size_t>(i * cols + j)];
    }
  }
}

void draw_color_bar(cv::Mat& img, const HeatMap& map, const PanelGeometry& geo, const Style& st, TextRenderer& text) {
  if (!geo.color_bar) return;
  const cv::Rect bar = *geo.color_bar;
  // Gradient rows from bar.y + 1 (t = 1) to bar.y + bar.height − 1 (t = 0): the ends are exact.
  const int top = bar.y + 1;
  const int bottom = bar.y + bar.height - 1;
  for (int r = top; r <= bottom; ++r) {
    const double t = bottom > top ? static_cast<double>(bottom - r) / (bottom - top) : 0.0;
    const cv::Vec3b c = bgr8(colormap_color(map.color_map, t));
    auto* line = img.ptr<cv::Vec3b>(r);
    for (int x = bar.x + 1; x < bar.x + bar.width; ++x) line[x] = c;
  }
  cv::rectangle(img, bar.tl(), {bar.x + bar.width, bar.y + bar.height}, cv::Scalar::all(0), st.frame, cv::LINE_8);
  const int x0 = bar.x + bar.width;
  for (const Tick& t : geo.color_axis.ticks.major) {
    const int y = static_cast<int>(std::lround(geo.color_axis.to_px(t.value)));
    cv::line(img, {x0, y}, {x0 + st.tick_length, y}, cv::Scalar::all(0), st.frame, cv::LINE_8);
    text.draw(img, t.label, {x0 + st.tick_length + st.pad / 2, y}, HAlign::left, VAlign::middle, st.tick_font,
              Color{0, 0, 0});
  }
  for (double v : geo.color_axis.ticks.minor) {
    const int y = static_cast<int>(std::lround(geo.color_axis.to_px(v)));
    cv::line(img, {x0, y}, {x0 + st.minor_tick_length, y}, cv::Scalar::all(0), st.frame, cv::LINE_8);
  }
  const auto [label, size] = text.fit(geo.color_label, bar.height + 2, st.label_font, std::min(8, st.label_font));
  text.draw_vertical(img, label, {geo.color_label_center_x, bar.y + bar.height / 2}, size, Color{0, 0, 0});
}

}  // namespace fftune::plot::internal
