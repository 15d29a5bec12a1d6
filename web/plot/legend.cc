#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "web/plot/legend_internal.h"
#include "web/plot/raster_internal.h"

namespace fftune::plot::internal {
namespace {

struct Metrics {
  int font;
  int sample;   // length of the line sample
  int gap;      // sample → label
  int inner;    // box padding
  int row;      // row pitch
  int spacing;  // between entries of a row below the panel
};

Metrics metrics(const Style& st) {
  const int f = st.tick_font;
  return {f, static_cast<int>(std::lround(2.2 * f)), static_cast<int>(std::lround(0.5 * f)),
          static_cast<int>(std::lround(0.55 * f)), TextRenderer::height(f) + static_cast<int>(std::lround(0.4 * f)),
          static_cast<int>(std::lround(1.5 * f))};
}

int entry_width(const LegendEntry& e, const Metrics& m, TextRenderer& text) {
  return m.sample + m.gap + text.width(e.label, m.font);
}

// Line sample (or swatch) and label of one entry; `middle` is the row's vertical centre line.
void draw_entry(cv::Mat& img, const LegendEntry& e, int x, int middle, const Metrics& m, TextRenderer& text) {
  // A near-white sample (a line meant for a dark heat map) would vanish on the legend's white: give it
  // a dark chip to sit on.
  const double luma = 0.299 * e.color.r + 0.587 * e.color.g + 0.114 * e.color.b;
  const int swatch_h = static_cast<int>(std::lround(0.75 * m.font));
  if (luma > 200.0) fill_rect(img, cv::Rect(x - 2, middle - swatch_h / 2 - 2, m.sample + 4, swatch_h + 4), cv::Scalar::all(70), 1.0);
  if (e.band) {
    fill_rect(img, cv::Rect(x, middle - swatch_h / 2, m.sample, swatch_h), to_bgr(e.color), e.alpha);
  } else {
    const Polyline sample{{static_cast<double>(x), static_cast<double>(middle)},
                          {static_cast<double>(x + m.sample), static_cast<double>(middle)}};
    stroke(img, {sample}, to_bgr(e.color), e.width_px, e.style);
    if (e.markers) dots(img, {{x + 0.5 * m.sample, static_cast<double>(middle)}}, to_bgr(e.color), marker_radius(e.width_px));
  }
  text.draw(img, e.label, {x + m.sample + m.gap, middle}, HAlign::left, VAlign::middle, m.font, Color{0, 0, 0});
}

// Greedy rows for the legend below a panel: indices of the first entry of each row.
std::vector<std::size_t> row_starts(const std::vector<LegendEntry>& entries, int width, const Metrics& m,
                                    TextRenderer& text) {
  std::vector<std::size_t> starts{0};
  int used = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int w = entry_width(entries[i], m, text);
    if (used > 0 && used + m.spacing + w > width) {
      starts.push_back(i);
      used = 0;
    }
    used += (used > 0 ? m.spacing : 0) + w;
  }
  return starts;
}

}  // namespace

cv::Size legend_box_size(const std::vector<LegendEntry>& entries, const Style& st, TextRenderer& text) {
  const Metrics m = metrics(st);
  int widest = 0;
  for (const LegendEntry& e : entries) widest = std::max(widest, entry_width(e, m, text));
  const int n = static_cast<int>(entries.size());
  return {2 * m.inner + widest, 2 * m.inner + n * m.row - (m.row - TextRenderer::height(m.font))};
}

int legend_flow_height(const std::vector<LegendEntry>& entries, int width, const Style& st, TextRenderer& text) {
  const Metrics m = metrics(st);
  const int rows = static_cast<int>(row_starts(entries, width, m, text).size());
  return rows * m.row - (m.row - TextRenderer::height(m.font));
}

cv::Rect corner_box(LegendPlacement corner, const cv::Rect& plot, cv::Size size, const Style& st) {
  const int inset = st.pad + st.frame;
  const bool right = corner == LegendPlacement::upper_right || corner == LegendPlacement::lower_right;
  const bool center = corner == LegendPlacement::upper_center || corner == LegendPlacement::lower_center;
  const bool upper = corner == LegendPlacement::upper_right || corner == LegendPlacement::upper_left ||
                     corner == LegendPlacement::upper_center;
  const int x = center ? plot.x + (plot.width - size.width) / 2
                : right ? plot.x + plot.width - inset - size.width
                        : plot.x + inset;
  const int y = upper ? plot.y + inset : plot.y + plot.height - inset - size.height;
  return {x, y, size.width, size.height};
}

namespace {
constexpr std::array<LegendPlacement, 6> kOrder{LegendPlacement::upper_right,  LegendPlacement::upper_left,
                                                LegendPlacement::lower_left,   LegendPlacement::lower_right,
                                                LegendPlacement::upper_center, LegendPlacement::lower_center};
}  // namespace

std::vector<cv::Rect> corner_candidates(const cv::Rect& plot, cv::Size size, const Style& st) {
  std::vector<cv::Rect> boxes;
  for (LegendPlacement corner : kOrder) boxes.push_back(corner_box(corner, plot, size, st) - plot.tl());
  return boxes;
}

LegendPlacement choose_corner(const cv::Mat& occupancy, const cv::Rect& plot, cv::Size size, const Style& st,
                              bool allow_outside) {
  const int inset = st.pad + st.frame;
  const bool fits = size.width + 2 * inset <= plot.width && size.height + 2 * inset <= plot.height;
  if (!fits) return allow_outside ? LegendPlacement::outside_below : LegendPlacement::upper_right;
  LegendPlacement best = kOrder[0];
  int best_count = -1;
  for (LegendPlacement corner : kOrder) {
    cv::Rect r = corner_box(corner, plot, size, st) - plot.tl();
    r &= cv::Rect(0, 0, occupancy.cols, occupancy.rows);
    const int count = cv::countNonZero(occupancy(r));
    if (best_count < 0 || count < best_count) {
      best = corner;
      best_count = count;
    }
  }
  const int tolerated = size.area() * 3 / 1000;  // a stray pixel or two in a corner of the box
  if (best_count > tolerated && allow_outside) return LegendPlacement::outside_below;
  return best;
}

void draw_legend_box(cv::Mat& img, const std::vector<LegendEntry>& entries, const cv::Rect& box, const Style& st,
                     TextRenderer& text) {
  const Metrics m = metrics(st);
  fill_rect(img, box, cv::Scalar::all(255), 0.9);
  cv::rectangle(img, box, cv::Scalar::all(190), 1, cv::LINE_8);
  const int text_h = TextRenderer::height(m.font);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int top = box.y + m.inner + static_cast<int>(i) * m.row;
    draw_entry(img, entries[i], box.x + m.inner, top + text_h / 2, m, text);
  }
}

void draw_legend_flow(cv::Mat& img, const std::vector<LegendEntry>& entries, int left, int width, int top,
                      const Style& st, TextRenderer& text) {
  const Metrics m = metrics(st);
  const std::vector<std::size_t> starts = row_starts(entries, width, m, text);
  const int text_h = TextRenderer::height(m.font);
  for (std::size_t r = 0; r < starts.size(); ++r) {
    const std::size_t end = r + 1 < starts.size() ? starts[r + 1] : entries.size();
    int row_width = 0;
    for (std::size_t i = starts[r]; i < end; ++i) row_width += (i > starts[r] ? m.spacing : 0) + entry_width(entries[i], m, text);
    int x = left + std::max(0, (width - row_width) / 2);
    const int middle = top + static_cast<int>(r) * m.row + text_h / 2;
    for (std::size_t i = starts[r]; i < end; ++i) {
      draw_entry(img, entries[i], x, middle, m, text);
      x += entry_width(entries[i], m, text) + m.spacing;
    }
  }
}

}  // namespace fftune::plot::internal
