// Entry points: validation of a Figure, the render pipeline (prepare → layout → legend placement →
// draw) and PNG encoding.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/common/error.h"
#include "web/plot/layout_internal.h"
#include "web/plot/legend_internal.h"
#include "web/plot/panel_internal.h"
#include "web/plot/plot.h"

namespace fftune::plot {
namespace {

std::string num(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.6g", v);
  return buf.data();
}

std::string index_field(const std::string& prefix, const char* name, std::size_t i) {
  return prefix + name + "[" + std::to_string(i) + "]";
}

void check_size(int v, const char* field) {
  FFTUNE_CHECK_ARG(v >= kMinFigureSizePx && v <= kMaxFigureSizePx, field,
                   "must be in [" + std::to_string(kMinFigureSizePx) + ", " + std::to_string(kMaxFigureSizePx) +
                       "] px, got " + std::to_string(v));
}

void check_range(const Limits& l, Scale scale, const std::string& field) {
  FFTUNE_CHECK_ARG(std::isfinite(l.min) && std::isfinite(l.max) && l.min < l.max, field,
                   "need finite min < max, got [" + num(l.min) + ", " + num(l.max) + "]");
  FFTUNE_CHECK_ARG(std::abs(l.min) <= 1e300 && std::abs(l.max) <= 1e300 &&
                       l.max - l.min > 1e-12 * std::max(std::abs(l.min), std::abs(l.max)),
                   field, "span of [" + num(l.min) + ", " + num(l.max) + "] is too small (or too large) to draw");
  FFTUNE_CHECK_ARG(scale == Scale::linear || l.min > 0.0, field,
                   "a log axis needs min > 0, got [" + num(l.min) + ", " + num(l.max) + "]");
}

void check_width(double w, const std::string& field) {
  FFTUNE_CHECK_ARG(std::isfinite(w) && w > 0.0 && w <= 50.0, field, "line width must be in (0, 50] px, got " + num(w));
}

void validate_panel(const Panel& p, const std::string& at) {
  if (p.x_limits) check_range(*p.x_limits, p.x_scale, at + "x_limits");
  if (p.y_limits) check_range(*p.y_limits, p.y_scale, at + "y_limits");
  for (std::size_t j = 0; j < p.series.size(); ++j) {
    const Series& s = p.series[j];
    const std::string f = index_field(at, "series", j);
    FFTUNE_CHECK_ARG(s.x.size() == s.y.size(), f + ".y",
                     "length " + std::to_string(s.y.size()) + " differs from x length " + std::to_string(s.x.size()));
    check_width(s.line_width, f + ".line_width");
  }
  for (std::size_t j = 0; j < p.bands.size(); ++j) {
    const Band& b = p.bands[j];
    const std::string f = index_field(at, "bands", j);
    FFTUNE_CHECK_ARG(b.lower.size() == b.x.size(), f + ".lower",
                     "length " + std::to_string(b.lower.size()) + " differs from x length " + std::to_string(b.x.size()));
    FFTUNE_CHECK_ARG(b.upper.size() == b.x.size(), f + ".upper",
                     "length " + std::to_string(b.upper.size()) + " differs from x length " + std::to_string(b.x.size()));
    FFTUNE_CHECK_ARG(b.alpha >= 0.0 && b.alpha <= 1.0, f + ".alpha", "must be in [0, 1], got " + num(b.alpha));
  }
  for (std::size_t j = 0; j < p.markers.size(); ++j) {
    const Marker& m = p.markers[j];
    const std::string f = index_field(at, "markers", j);
    FFTUNE_CHECK_ARG(std::isfinite(m.value), f + ".value", "must be finite, got " + num(m.value));
    check_width(m.line_width, f + ".line_width");
  }
  for (std::size_t j = 0; j < p.rectangles.size(); ++j) {
    const Rectangle& r = p.rectangles[j];
    const std::string f = index_field(at, "rectangles", j);
    check_range(r.x, p.x_scale, f + ".x");
    check_range(r.y, p.y_scale, f + ".y");
    check_width(r.line_width, f + ".line_width");
  }
  if (p.heat_map) {
    const HeatMap& h = *p.heat_map;
    check_range(h.x_range, p.x_scale, at + "heat_map.x_range");
    check_range(h.y_range, p.y_scale, at + "heat_map.y_range");
    if (h.color_limits)
      check_range(*h.color_limits, h.log_color ? Scale::log10 : Scale::linear, at + "heat_map.color_limits");
  }
}

void validate(const Figure& f) {
  check_size(f.width_px, "width_px");
  check_size(f.height_px, "height_px");
  FFTUNE_CHECK_ARG(!f.panels.empty(), "panels", "a figure needs at least one panel");
  FFTUNE_CHECK_ARG(f.height_ratios.empty() || f.height_ratios.size() == f.panels.size(), "height_ratios",
                   "need one ratio per panel (" + std::to_string(f.panels.size()) + "), got " +
                       std::to_string(f.height_ratios.size()));
  for (std::size_t i = 0; i < f.height_ratios.size(); ++i)
    FFTUNE_CHECK_ARG(std::isfinite(f.height_ratios[i]) && f.height_ratios[i] > 0.0, index_field("", "height_ratios", i),
                     "must be positive and finite, got " + num(f.height_ratios[i]));
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    validate_panel(f.panels[i], index_field("", "panels", i) + ".");
    FFTUNE_CHECK_ARG(!f.share_x || f.panels[i].x_scale == f.panels[0].x_scale, index_field("", "panels", i) + ".x_scale",
                     "share_x needs the same x scale in every panel");
  }
}

}  // namespace

cv::Mat render(const Figure& f, FigureLayout* layout) {
  using namespace internal;
  validate(f);
  const Style st = Style::for_size(f.width_px, f.height_px);
  TextRenderer& text = TextRenderer::for_this_thread();
  const std::size_t n = f.panels.size();

  std::optional<Limits> shared_x;
  for (const Panel& p : f.panels)
    if (!shared_x && p.x_limits) shared_x = p.x_limits;
  std::vector<PreparedPanel> prep;
  prep.reserve(n);
  for (const Panel& p : f.panels) prep.push_back(prepare_panel(p, st, f.share_x ? shared_x : p.x_limits));

  // Layout, then legends: a crowded automatic legend goes below its panel, which needs a second layout.
  std::vector<int> below(n, 0);
  FigureGeometry geo = layout_figure(f, prep, st, below, text);
  std::vector<cv::Size> legend_size(n);
  std::vector<LegendPlacement> placement(n, LegendPlacement::hidden);
  bool relayout = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Panel& p = f.panels[i];
    if (prep[i].legend_entries.empty() || p.legend == LegendPlacement::hidden) continue;
    legend_size[i] = legend_box_size(prep[i].legend_entries, st, text);
    placement[i] = p.legend;
    if (p.legend == LegendPlacement::automatic)
      placement[i] = choose_corner(
          occupancy_mask(prep[i], geo.panels[i], st, text, corner_candidates(geo.panels[i].plot, legend_size[i], st)),
          geo.panels[i].plot, legend_size[i], st, true);
    if (placement[i] == LegendPlacement::outside_below) {
      below[i] = legend_flow_height(prep[i].legend_entries, geo.panels[i].plot.width, st, text);
      relayout = true;
    }
  }
  if (relayout) geo = layout_figure(f, prep, st, below, text);
  for (std::size_t i = 0; i < n; ++i) {
    PanelGeometry& g = geo.panels[i];
    if (relayout && f.panels[i].legend == LegendPlacement::automatic && placement[i] != LegendPlacement::hidden &&
        placement[i] != LegendPlacement::outside_below)  // the plot area changed: choose the corner again
      placement[i] = choose_corner(occupancy_mask(prep[i], g, st, text, corner_candidates(g.plot, legend_size[i], st)), g.plot,
                                   legend_size[i], st, false);
    g.legend = placement[i];
    if (g.legend != LegendPlacement::hidden && g.legend != LegendPlacement::outside_below)
      g.legend_box = corner_box(g.legend, g.plot, legend_size[i], st);
  }

  cv::Mat img(f.height_px, f.width_px, CV_8UC3, cv::Scalar::all(255));
  if (!f.title.empty()) {
    const auto [title, size] = text.fit(f.title, f.width_px - 2 * st.pad, st.figure_title_font,
                                        std::min(9, st.figure_title_font), Weight::bold);
    // centred over the plot areas, shifted as far as needed to stay inside the image
    const int half = text.width(title, size, Weight::bold) / 2;
    const int center = std::clamp(geo.title_center_x, st.pad + half, std::max(st.pad + half, f.width_px - st.pad - half));
    text.draw(img, title, {center, geo.title_top}, HAlign::center, VAlign::top, size, Color{0, 0, 0}, Weight::bold);
  }
  for (std::size_t i = 0; i < n; ++i) draw_panel(img, prep[i], geo.panels[i], st, text);

  if (layout != nullptr) {
    layout->panels.clear();
    for (const PanelGeometry& g : geo.panels) {
      PanelLayout pl{g.plot, g.x.limits, g.y.limits, g.color_bar, std::nullopt};
      if (g.legend != LegendPlacement::hidden && g.legend != LegendPlacement::outside_below) pl.legend = g.legend_box;
      layout->panels.push_back(pl);
    }
  }
  return img;
}

std::vector<unsigned char> render_png(const Figure& figure) {
  const cv::Mat img = render(figure);
  std::vector<unsigned char> png;
  // zlib's FILTERED strategy at OpenCV's default level: about 3× faster than level 3 on our mostly
  // white figures, for PNGs about 1.5× larger (~100 kB for a 1000×600 Bode plot) — served on a LAN,
  // time matters more than bytes.
  if (!cv::imencode(".png", img, png, {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FILTERED}))
    throw std::runtime_error("render_png: PNG encoding failed");
  return png;
}

}  // namespace fftune::plot
