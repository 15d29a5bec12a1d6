#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/common/error.h"
#include "web/plot/layout_internal.h"

namespace fftune::plot::internal {
namespace {

constexpr int kMinPlotPx = 20;  // smallest plot area (either direction) worth drawing

// x is tight (a time or frequency axis ends where the data ends) unless dots are drawn at the
// samples: those would be cut in half at the frame.
bool has_markers(const Panel& p) {
  return std::any_of(p.series.begin(), p.series.end(), [](const Series& s) { return s.markers; });
}

AxisRequest x_request(const Panel& p, const PreparedPanel& prep) {
  return {p.x_scale, prep.x_rule, p.x_limits, prep.x_data, has_markers(p) ? kXMarkerPadding : 0.0};
}

AxisRequest y_request(const Panel& p, const PreparedPanel& prep) {
  return {p.y_scale, prep.y_rule, p.y_limits, prep.y_data, p.heat_map ? 0.0 : kYPadding};
}

// The x axis every panel uses when share_x: the first panel's fixed limits, else all data.
AxisRequest shared_x_request(const Figure& f, const std::vector<PreparedPanel>& prep) {
  AxisRequest r = x_request(f.panels.back(), prep.back());
  r.fixed.reset();
  r.data = Extent{};
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    if (!r.fixed && f.panels[i].x_limits) r.fixed = f.panels[i].x_limits;
    r.data.add(prep[i].x_data);
    if (has_markers(f.panels[i])) r.pad = kXMarkerPadding;
  }
  return r;
}

std::string shared_x_label(const Figure& f) {
  if (!f.panels.back().x_label.empty()) return f.panels.back().x_label;
  for (const Panel& p : f.panels)
    if (!p.x_label.empty()) return p.x_label;
  return {};
}

// Room the colour bar of a heat-map panel takes right of the plot area.
int color_bar_block(const PanelGeometry& g, const Style& st, TextRenderer& text) {
  const int bar = std::max(10, static_cast<int>(std::lround(16 * st.scale)));
  int w = 2 * st.pad + bar + st.tick_length + st.pad / 2 + widest_tick_label(g.color_axis, st, text) + st.pad;
  if (!g.color_label.empty()) w += TextRenderer::height(st.label_font) + st.pad;
  return w;
}

// How far the x tick labels stick out of [plot_left, plot_right].
std::pair<int, int> x_label_overhang(const AxisModel& x, const Style& st, TextRenderer& text) {
  int left = 0;
  int right = 0;
  for (const Tick& t : x.ticks.major) {
    const double p = x.to_px(t.value);
    const double half = 0.5 * text.width(t.label, st.tick_font);
    left = std::max(left, static_cast<int>(std::ceil(x.px_lo + half - p)));
    right = std::max(right, static_cast<int>(std::ceil(p + half - x.px_hi)));
  }
  return {left, right};
}

void map_x(AxisModel& a, int left, int width) {
  a.px_lo = left;
  a.px_hi = left + width;
}

}  // namespace

namespace {

// One layout pass. label_row[i]: reserve the x-label row under panel i even if its label is empty
// (an x multiplier found only once the x axis exists needs it).
FigureGeometry layout_pass(const Figure& f, const std::vector<PreparedPanel>& prep, const Style& st,
                           const std::vector<int>& legend_outside_height, const std::vector<bool>& label_row,
                           TextRenderer& text) {
  const std::size_t n = f.panels.size();
  const int tick_h = TextRenderer::height(st.tick_font);
  const int label_h = TextRenderer::height(st.label_font);
  FigureGeometry geo;
  geo.panels.resize(n);

  // Vertical budget.
  int y = st.pad;
  if (!f.title.empty()) {
    geo.title_top = y;
    y += TextRenderer::height(st.figure_title_font) + st.pad;
  }
  std::vector<int> above(n);
  std::vector<int> below(n);
  // An outside legend of an upper shared-x panel goes above its plot area: under it, it would sit
  // on top of the next panel and read as that one's.
  auto legend_above = [&](std::size_t i) { return legend_outside_height[i] > 0 && f.share_x && i + 1 < n; };
  int fixed_height = y + st.pad;
  for (std::size_t i = 0; i < n; ++i) {
    const Panel& p = f.panels[i];
    PanelGeometry& g = geo.panels[i];
    g.x_tick_labels = !f.share_x || i + 1 == n;
    g.x_label = g.x_tick_labels ? (f.share_x ? shared_x_label(f) : p.x_label) : std::string();
    g.y_label = p.y_label;
    // Half a tick label sticks out above the top y tick / below the bottom one.
    above[i] = p.title.empty() ? tick_h / 2 + 1 : TextRenderer::height(st.title_font) + st.pad;
    if (legend_above(i)) above[i] += legend_outside_height[i] + st.pad;
    below[i] = g.x_tick_labels ? st.tick_length + st.pad / 2 + tick_h : tick_h / 2 + 1;
    if (g.x_tick_labels && (!g.x_label.empty() || label_row[i])) below[i] += st.pad / 2 + label_h;
    if (legend_outside_height[i] > 0 && !legend_above(i)) below[i] += st.pad + legend_outside_height[i];
    fixed_height += above[i] + below[i] + (i > 0 ? st.pad : 0);
  }
  const double ratio_sum = f.height_ratios.empty() ? static_cast<double>(n)
                                                   : std::accumulate(f.height_ratios.begin(), f.height_ratios.end(), 0.0);
  const int available = f.height_px - fixed_height;
  FFTUNE_CHECK_ARG(available >= static_cast<int>(kMinPlotPx * n), "height_px",
                   std::to_string(f.height_px) + " px is too small for the plot areas of " + std::to_string(n) +
                       " panel(s) and their labels; need at least " +
                       std::to_string(fixed_height + kMinPlotPx * static_cast<int>(n)) + " px");
  std::vector<int> heights(n);
  int used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = f.height_ratios.empty() ? 1.0 : f.height_ratios[i];
    heights[i] = i + 1 == n ? available - used
                            : std::max(kMinPlotPx, static_cast<int>(std::lround(available * r / ratio_sum)));
    heights[i] = std::max(kMinPlotPx, heights[i]);
    used += heights[i];
  }

  // y axes and colour-bar axes first: their labels set the left and right margins.
  bool any_y_label = false;
  int widest_y = 0;
  int right = 2 * st.pad;
  for (std::size_t i = 0; i < n; ++i) {
    const Panel& p = f.panels[i];
    PanelGeometry& g = geo.panels[i];
    g.y = make_axis(y_request(p, prep[i]), heights[i], false, st, text);
    if (!g.y.ticks.multiplier.empty()) g.y_label = label_with_multiplier(g.y_label, g.y.ticks.multiplier);
    any_y_label = any_y_label || !g.y_label.empty();
    widest_y = std::max(widest_y, widest_tick_label(g.y, st, text));
    if (p.heat_map) {
      AxisRequest c{p.heat_map->log_color ? Scale::log10 : Scale::linear, TickRule::plain, prep[i].color_range, {}, 0.0};
      g.color_axis = make_axis(c, heights[i], false, st, text);
      g.color_label = label_with_multiplier(p.heat_map->color_label, g.color_axis.ticks.multiplier);
      right = std::max(right, color_bar_block(g, st, text));
    }
  }
  const int y_label_band = any_y_label ? label_h + st.pad : 0;
  int left = st.pad + y_label_band + widest_y + st.pad / 2 + st.tick_length;

  // x axes; widen the margins if the outer tick labels stick out, then redo them once.
  auto make_x_axes = [&]() {
    const int width = f.width_px - left - right;
    FFTUNE_CHECK_ARG(width >= kMinPlotPx, "width_px",
                     std::to_string(f.width_px) + " px is too small for the plot area beside the axis labels; need at least " +
                         std::to_string(left + right + kMinPlotPx) + " px");
    if (f.share_x) {
      AxisModel shared = make_axis(shared_x_request(f, prep), width, true, st, text);
      map_x(shared, left, width);
      for (PanelGeometry& g : geo.panels) g.x = shared;
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        geo.panels[i].x = make_axis(x_request(f.panels[i], prep[i]), width, true, st, text);
        map_x(geo.panels[i].x, left, width);
      }
    }
  };
  make_x_axes();
  int need_left = 0;
  int need_right = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!geo.panels[i].x_tick_labels) continue;
    const auto [l, r] = x_label_overhang(geo.panels[i].x, st, text);
    need_left = std::max(need_left, l + st.pad);
    need_right = std::max(need_right, r + st.pad);
  }
  if (need_left > left || need_right > right) {
    left = std::max(left, need_left);
    right = std::max(right, need_right);
    make_x_axes();
  }
  const int width = f.width_px - left - right;

  // Place the panels.
  for (std::size_t i = 0; i < n; ++i) {
    PanelGeometry& g = geo.panels[i];
    const Panel& p = f.panels[i];
    if (i > 0) y += st.pad;
    y += above[i];
    g.plot = cv::Rect(left, y, width, heights[i]);
    g.y.px_lo = g.plot.y + g.plot.height;
    g.y.px_hi = g.plot.y;
    if (!g.x.ticks.multiplier.empty()) g.x_label = label_with_multiplier(g.x_label, g.x.ticks.multiplier);
    g.x_tick_label_top = g.plot.y + g.plot.height + st.tick_length + st.pad / 2;
    g.x_label_top = g.x_tick_label_top + tick_h + st.pad / 2;
    g.title_bottom = g.plot.y - st.pad;
    g.legend_row_top = (g.x_label.empty() && !label_row[i] ? g.x_tick_label_top + tick_h : g.x_label_top + label_h) + st.pad;
    if (legend_above(i)) {
      g.legend_row_top = g.plot.y - st.pad / 2 - legend_outside_height[i];
      g.title_bottom = g.legend_row_top - st.pad;
    }
    g.y_label_center_x = st.pad + label_h / 2;
    if (p.heat_map) {
      const int bar = std::max(10, static_cast<int>(std::lround(16 * st.scale)));
      g.color_bar = cv::Rect(g.plot.x + g.plot.width + 2 * st.pad, g.plot.y, bar, g.plot.height);
      g.color_axis.px_lo = g.plot.y + g.plot.height - 1;  // first and last gradient rows
      g.color_axis.px_hi = g.plot.y + 1;
      g.color_label_center_x = g.color_bar->x + bar + st.tick_length + st.pad / 2 +
                               widest_tick_label(g.color_axis, st, text) + st.pad + label_h / 2;
    }
    y += heights[i] + below[i];
  }
  geo.title_center_x = left + width / 2;
  return geo;
}

}  // namespace

FigureGeometry layout_figure(const Figure& f, const std::vector<PreparedPanel>& prep, const Style& st,
                             const std::vector<int>& legend_outside_height, TextRenderer& text) {
  std::vector<bool> label_row(f.panels.size(), false);
  FigureGeometry geo = layout_pass(f, prep, st, legend_outside_height, label_row, text);
  bool again = false;
  for (std::size_t i = 0; i < geo.panels.size(); ++i) {
    const PanelGeometry& g = geo.panels[i];
    const std::string& given = f.share_x ? shared_x_label(f) : f.panels[i].x_label;
    if (g.x_tick_labels && given.empty() && !g.x_label.empty()) again = label_row[i] = true;  // a lone ×10ⁿ
  }
  return again ? layout_pass(f, prep, st, legend_outside_height, label_row, text) : geo;
}

}  // namespace fftune::plot::internal
