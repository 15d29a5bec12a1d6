#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "web/plot/decimate.h"
#include "web/plot/heatmap_internal.h"
#include "web/plot/legend_internal.h"
#include "web/plot/panel_internal.h"
#include "web/plot/raster_internal.h"

namespace fftune::plot::internal {
namespace {

const Color kBlack{0, 0, 0};
const cv::Scalar kMajorGrid = cv::Scalar::all(222);
const cv::Scalar kMinorGrid = cv::Scalar::all(239);

bool on_scale(double v, Scale s) { return std::isfinite(v) && (s == Scale::linear || v > 0.0); }

// Runs of representable samples in plot-local pixels (a gap at every NaN/Inf, or ≤ 0 on a log
// axis), each run M4-decimated on the fly (see decimate.h).
std::vector<Polyline> sample_runs(const Eigen::VectorXd& xs, const Eigen::VectorXd& ys, const PanelGeometry& g) {
  std::vector<Polyline> runs;
  MinMaxDecimator run;
  auto flush = [&] {
    if (!run.empty()) runs.push_back(run.take());
  };
  for (Eigen::Index k = 0; k < xs.size(); ++k) {
    const double px = g.x.to_px(xs[k]) - g.plot.x;
    const double py = g.y.to_px(ys[k]) - g.plot.y;
    if (!std::isfinite(xs[k]) || !std::isfinite(ys[k]) || !std::isfinite(px) || !std::isfinite(py)) {
      flush();
      continue;
    }
    run.add({px, py});
  }
  flush();
  return runs;
}

std::vector<Polyline> band_polygons(const Band& b, const PanelGeometry& g) {
  std::vector<Polyline> polygons;
  Eigen::Index k = 0;
  const Eigen::Index n = b.x.size();
  while (k < n) {
    MinMaxDecimator upper;
    MinMaxDecimator lower;
    for (; k < n; ++k) {  // a run of representable samples, each mapped once
      const double x = g.x.to_px(b.x[k]), up = g.y.to_px(b.upper[k]), low = g.y.to_px(b.lower[k]);
      if (!std::isfinite(x) || !std::isfinite(up) || !std::isfinite(low)) break;
      const double px = x - g.plot.x;
      upper.add({px, up - g.plot.y});
      lower.add({px, low - g.plot.y});
    }
    if (upper.empty()) {
      ++k;  // not representable
      continue;
    }
    Polyline poly = upper.take();
    const Polyline low = lower.take();
    if (poly.size() + low.size() < 3) continue;
    poly.insert(poly.end(), low.rbegin(), low.rend());
    polygons.push_back(std::move(poly));
  }
  return polygons;
}

bool same_mapping(const AxisModel& a, const AxisModel& b) {
  return a.scale == b.scale && a.limits.min == b.limits.min && a.limits.max == b.limits.max && a.px_lo == b.px_lo && a.px_hi == b.px_hi;
}

}  // namespace

struct PreparedPanel::Lines {
  cv::Rect plot;
  AxisModel x, y;
  std::vector<std::vector<Polyline>> series;  // sample_runs of each series
  std::vector<std::vector<Polyline>> bands;   // band_polygons of each band
};

namespace {

const PreparedPanel::Lines& lines_for(const PreparedPanel& prep, const PanelGeometry& g) {
  const PreparedPanel::Lines* cached = prep.lines.get();
  if (cached != nullptr && cached->plot == g.plot && same_mapping(cached->x, g.x) && same_mapping(cached->y, g.y)) return *cached;
  auto lines = std::make_shared<PreparedPanel::Lines>();
  lines->plot = g.plot;
  lines->x = g.x;
  lines->y = g.y;
  for (const Series& s : prep.panel->series) lines->series.push_back(sample_runs(s.x, s.y, g));
  for (const Band& b : prep.panel->bands) lines->bands.push_back(band_polygons(b, g));
  prep.lines = lines;
  return *lines;
}

// only_in: see stroke (masks only).
void draw_series(cv::Mat& roi, const Series& s, const std::vector<Polyline>& runs, Color color, const PanelGeometry& g, const Style& st,
                 bool mask, const std::vector<cv::Rect>* only_in) {
  const double width = st.line_px(s.line_width) + (mask ? 2.0 : 0.0);
  const cv::Scalar ink = mask ? cv::Scalar::all(255) : to_bgr(color);
  std::vector<Polyline> lines;
  Polyline isolated;  // a run of one sample would be invisible as a line: draw it as a dot
  for (const Polyline& r : runs) (r.size() == 1 ? isolated.push_back(r.front()) : lines.push_back(r));
  stroke_clipped(roi, lines, ink, width, s.style, only_in);
  dots(roi, isolated, ink, std::max(1.0, 0.8 * width));
  if (!s.markers) return;
  const double radius = marker_radius(width);
  Polyline at;
  for (Eigen::Index k = 0; k < s.x.size(); ++k) {
    const cv::Point2d p(g.x.to_px(s.x[k]) - g.plot.x, g.y.to_px(s.y[k]) - g.plot.y);
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    if (!at.empty() && std::hypot(p.x - at.back().x, p.y - at.back().y) < radius) continue;  // overlapping dot
    at.push_back(p);
  }
  dots(roi, at, ink, radius);
}

void draw_marker_line(cv::Mat& roi, const Marker& m, const PanelGeometry& g, const Style& st, bool mask) {
  const cv::Scalar ink = mask ? cv::Scalar::all(255) : to_bgr(m.color);
  const double width = st.line_px(m.line_width);
  Polyline line;
  if (m.orientation == Orientation::vertical) {
    const double px = g.x.to_px(m.value) - g.plot.x;
    if (!(px >= 0.0 && px <= g.plot.width)) return;
    line = {{px, -2.0}, {px, g.plot.height + 2.0}};
  } else {
    const double py = g.y.to_px(m.value) - g.plot.y;
    if (!(py >= 0.0 && py <= g.plot.height)) return;
    line = {{-2.0, py}, {g.plot.width + 2.0, py}};
  }
  stroke_clipped(roi, {line}, ink, width, m.style);
}

struct PlacedLabel {
  std::string text;
  cv::Rect box;  // text box in image coordinates
  Color color;
};

// Outlines of the panel's rectangles in image pixels (marker labels keep clear of them).
std::vector<cv::Rect> rectangle_boxes(const Panel& p, const PanelGeometry& g) {
  std::vector<cv::Rect> boxes;
  for (const Rectangle& r : p.rectangles) {
    const double x0 = g.x.to_px(r.x.min);
    const double x1 = g.x.to_px(r.x.max);
    const double y0 = g.y.to_px(r.y.min);
    const double y1 = g.y.to_px(r.y.max);
    if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1)) continue;
    boxes.emplace_back(cv::Point(static_cast<int>(std::min(x0, x1)) - 2, static_cast<int>(std::min(y0, y1)) - 20),
                       cv::Point(static_cast<int>(std::max(x0, x1)) + 2, static_cast<int>(std::max(y0, y1)) + 2));
  }
  return boxes;
}

// Marker labels: vertical markers near the top, right of the line (left if it would not fit),
// stacked downwards when they would collide; horizontal markers above the line, as far right as they
// stay clear of rectangles and other labels (else below the line, else at the right end regardless).
std::vector<PlacedLabel> marker_labels(const Panel& p, const PanelGeometry& g, const Style& st, TextRenderer& text) {
  std::vector<PlacedLabel> placed;
  const std::vector<cv::Rect> obstacles = rectangle_boxes(p, g);
  auto collides = [&](const cv::Rect& box) {
    for (const PlacedLabel& other : placed)
      if ((box & other.box).area() > 0) return true;
    for (const cv::Rect& r : obstacles)
      if ((box & r).area() > 0) return true;
    return false;
  };
  const int font = st.tick_font;
  const int gap = std::max(3, st.pad / 2 + 1);
  const int left_edge = g.plot.x + st.pad;
  const int right_edge = g.plot.x + g.plot.width - st.pad;
  for (const Marker& m : p.markers) {
    if (m.label.empty()) continue;
    const int w = text.width(m.label, font);
    const int h = TextRenderer::height(font);
    cv::Rect box;
    if (m.orientation == Orientation::vertical) {
      const double px = g.x.to_px(m.value);
      if (!(px >= g.plot.x && px <= g.plot.x + g.plot.width)) continue;
      int x = static_cast<int>(std::lround(px)) + gap;
      if (x + w > right_edge) x = static_cast<int>(std::lround(px)) - gap - w;
      box = cv::Rect(x, g.plot.y + st.pad, w, h);
      for (bool moved = true; moved;) {
        moved = false;
        for (const PlacedLabel& other : placed)
          if ((box & other.box).area() > 0) {
            box.y = other.box.y + other.box.height + 2;
            moved = true;
          }
      }
    } else {
      const double py = g.y.to_px(m.value);
      if (!(py >= g.plot.y && py <= g.plot.y + g.plot.height)) continue;
      const int line = static_cast<int>(std::lround(py));
      const int above = line - gap - h >= g.plot.y + st.pad ? line - gap - h : line + gap;
      const int below = line + gap + h <= g.plot.y + g.plot.height - st.pad ? line + gap : above;
      // Slide along the line from the right end to the left end, above first, then below.
      box = cv::Rect(right_edge - w, above, w, h);
      const int step = std::max(4, h / 2);
      bool found = false;
      for (int y : {above, below}) {
        for (int x = right_edge - w; x >= left_edge && !found; x -= step)
          if (!collides({x, y, w, h})) {
            box = cv::Rect(x, y, w, h);
            found = true;
          }
      }
    }
    placed.push_back({m.label, box, m.color});
  }
  return placed;
}

void draw_rectangles(cv::Mat& roi, const PreparedPanel& prep, const PanelGeometry& g, const Style& st, bool mask,
                     TextRenderer& text) {
  const Panel& p = *prep.panel;
  for (std::size_t i = 0; i < p.rectangles.size(); ++i) {
    const Rectangle& r = p.rectangles[i];
    const double x0 = g.x.to_px(r.x.min) - g.plot.x;
    const double x1 = g.x.to_px(r.x.max) - g.plot.x;
    const double y0 = g.y.to_px(r.y.min) - g.plot.y;
    const double y1 = g.y.to_px(r.y.max) - g.plot.y;
    if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1)) continue;
    const cv::Scalar ink = mask ? cv::Scalar::all(255) : to_bgr(prep.rectangle_colors[i]);
    stroke_clipped(roi, {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}}}, ink, st.line_px(r.line_width), r.style);
    if (r.label.empty()) continue;
    // Above the top-left corner (clear of what the rectangle outlines), inside if there is no room.
    const int left = static_cast<int>(std::lround(std::min(x0, x1)));
    const int top = static_cast<int>(std::lround(std::min(y0, y1)));
    const bool above = top - TextRenderer::height(st.tick_font) - 3 >= 0;
    const cv::Point anchor(left + 1, above ? top - 3 : top + 3);
    const VAlign v = above ? VAlign::bottom : VAlign::top;
    if (mask)
      cv::rectangle(roi, text.box(r.label, anchor, HAlign::left, v, st.tick_font), cv::Scalar::all(255), cv::FILLED);
    else
      text.draw(roi, r.label, anchor, HAlign::left, v, st.tick_font, prep.rectangle_colors[i]);
  }
}

// Data layers in drawing order; `mask` draws everything in 255 on a 1-channel plot-sized image
// (the series' lines only where they can reach `only_in`, if given: see stroke).
void draw_data(cv::Mat& roi, const PreparedPanel& prep, const PanelGeometry& g, const Style& st, bool mask,
               TextRenderer& text, const std::vector<cv::Rect>* only_in = nullptr) {
  const Panel& p = *prep.panel;
  const PreparedPanel::Lines& lines = lines_for(prep, g);
  for (std::size_t i = 0; i < p.bands.size(); ++i) {
    const double alpha = mask ? 1.0 : std::clamp(p.bands[i].alpha, 0.0, 1.0);
    fill_polygons(roi, lines.bands[i], mask ? cv::Scalar::all(255) : to_bgr(prep.band_colors[i]), alpha);
  }
  for (std::size_t i = 0; i < p.series.size(); ++i) draw_series(roi, p.series[i], lines.series[i], prep.series_colors[i], g, st, mask, only_in);
  for (const Marker& m : p.markers) draw_marker_line(roi, m, g, st, mask);
  draw_rectangles(roi, prep, g, st, mask, text);
}

// Minor ticks closer than 3 px are noise: leave them out.
bool minor_ticks_readable(const std::vector<double>& minor, const AxisModel& axis) {
  for (std::size_t i = 1; i < minor.size(); ++i)
    if (std::abs(axis.to_px(minor[i]) - axis.to_px(minor[i - 1])) < 3.0) return false;
  return true;
}

void draw_grid(cv::Mat& img, const PanelGeometry& g, const Style& st) {
  const int x0 = g.plot.x;
  const int x1 = g.plot.x + g.plot.width;
  const int y0 = g.plot.y;
  const int y1 = g.plot.y + g.plot.height;
  auto vertical = [&](double v, const cv::Scalar& c) {
    const int px = static_cast<int>(std::lround(g.x.to_px(v)));
    if (px > x0 && px < x1) cv::line(img, {px, y0 + 1}, {px, y1 - 1}, c, st.frame, cv::LINE_8);
  };
  auto horizontal = [&](double v, const cv::Scalar& c) {
    const int py = static_cast<int>(std::lround(g.y.to_px(v)));
    if (py > y0 && py < y1) cv::line(img, {x0 + 1, py}, {x1 - 1, py}, c, st.frame, cv::LINE_8);
  };
  if (minor_ticks_readable(g.x.ticks.minor, g.x))
    for (double v : g.x.ticks.minor) vertical(v, kMinorGrid);
  if (minor_ticks_readable(g.y.ticks.minor, g.y))
    for (double v : g.y.ticks.minor) horizontal(v, kMinorGrid);
  for (const Tick& t : g.x.ticks.major) vertical(t.value, kMajorGrid);
  for (const Tick& t : g.y.ticks.major) horizontal(t.value, kMajorGrid);
}

void draw_axes(cv::Mat& img, const Panel& p, const PanelGeometry& g, const Style& st, TextRenderer& text) {
  const cv::Scalar black = cv::Scalar::all(0);
  const int bottom = g.plot.y + g.plot.height;
  cv::rectangle(img, g.plot.tl(), {g.plot.x + g.plot.width, bottom}, black, st.frame, cv::LINE_8);
  const bool x_minor = minor_ticks_readable(g.x.ticks.minor, g.x);
  const bool y_minor = minor_ticks_readable(g.y.ticks.minor, g.y);
  for (const Tick& t : g.x.ticks.major) {
    const int px = static_cast<int>(std::lround(g.x.to_px(t.value)));
    cv::line(img, {px, bottom}, {px, bottom + st.tick_length}, black, st.frame, cv::LINE_8);
    if (g.x_tick_labels)
      text.draw(img, t.label, {px, g.x_tick_label_top}, HAlign::center, VAlign::top, st.tick_font, kBlack);
  }
  if (x_minor)
    for (double v : g.x.ticks.minor) {
      const int px = static_cast<int>(std::lround(g.x.to_px(v)));
      cv::line(img, {px, bottom}, {px, bottom + st.minor_tick_length}, black, st.frame, cv::LINE_8);
    }
  const int label_right = g.plot.x - st.tick_length - st.pad / 2;
  for (const Tick& t : g.y.ticks.major) {
    const int py = static_cast<int>(std::lround(g.y.to_px(t.value)));
    cv::line(img, {g.plot.x - st.tick_length, py}, {g.plot.x, py}, black, st.frame, cv::LINE_8);
    text.draw(img, t.label, {label_right, py}, HAlign::right, VAlign::middle, st.tick_font, kBlack);
  }
  if (y_minor)
    for (double v : g.y.ticks.minor) {
      const int py = static_cast<int>(std::lround(g.y.to_px(v)));
      cv::line(img, {g.plot.x - st.minor_tick_length, py}, {g.plot.x, py}, black, st.frame, cv::LINE_8);
    }
  // Labels longer than their panel shrink (to 8 px at most) and are then elided, never overlapping
  // the neighbouring panel's.
  const int center_x = g.plot.x + g.plot.width / 2;
  const int min_font = std::min(8, st.label_font);
  if (!g.x_label.empty()) {
    const auto [label, size] = text.fit(g.x_label, g.plot.width, st.label_font, min_font);
    text.draw(img, label, {center_x, g.x_label_top}, HAlign::center, VAlign::top, size, kBlack);
  }
  if (!g.y_label.empty()) {
    const auto [label, size] = text.fit(g.y_label, g.plot.height + 2, st.label_font, min_font);
    text.draw_vertical(img, label, {g.y_label_center_x, g.plot.y + g.plot.height / 2}, size, kBlack);
  }
  if (!p.title.empty()) {
    const auto [title, size] = text.fit(p.title, g.plot.width, st.title_font, min_font);
    text.draw(img, title, {center_x, g.title_bottom}, HAlign::center, VAlign::bottom, size, kBlack);
  }
}

}  // namespace

PreparedPanel prepare_panel(const Panel& panel, const Style& st, const std::optional<Limits>& visible_x) {
  PreparedPanel prep;
  prep.panel = &panel;
  std::size_t next = 0;
  for (const Series& s : panel.series) prep.series_colors.push_back(s.color ? *s.color : palette_color(next++));
  next = 0;
  for (const Band& b : panel.bands) prep.band_colors.push_back(b.color ? *b.color : palette_color(next++));
  for (const Rectangle& r : panel.rectangles)
    prep.rectangle_colors.push_back(r.color ? *r.color : panel.heat_map ? Color{255, 255, 255} : kBlack);
  prep.x_rule = resolve_tick_rule(panel.x_ticks, panel.x_label);
  prep.y_rule = resolve_tick_rule(panel.y_ticks, panel.y_label);

  const Scale xs = panel.x_scale;
  const Scale ys = panel.y_scale;
  auto visible = [&](double x) { return !visible_x || (x >= visible_x->min && x <= visible_x->max); };
  for (const Series& s : panel.series)
    for (Eigen::Index k = 0; k < s.x.size(); ++k) {
      if (!on_scale(s.x[k], xs) || !on_scale(s.y[k], ys)) continue;
      prep.x_data.add(s.x[k], xs);
      if (visible(s.x[k])) prep.y_data.add(s.y[k], ys);
      prep.has_data = true;
    }
  for (const Band& b : panel.bands)
    for (Eigen::Index k = 0; k < b.x.size(); ++k) {
      if (!on_scale(b.x[k], xs) || !on_scale(b.lower[k], ys) || !on_scale(b.upper[k], ys)) continue;
      prep.x_data.add(b.x[k], xs);
      if (visible(b.x[k])) {
        prep.y_data.add(b.lower[k], ys);
        prep.y_data.add(b.upper[k], ys);
      }
      prep.has_data = true;
    }
  if (panel.heat_map && panel.heat_map->values.size() > 0) {
    const HeatMap& h = *panel.heat_map;
    prep.x_data.add(h.x_range.min, xs);
    prep.x_data.add(h.x_range.max, xs);
    prep.y_data.add(h.y_range.min, ys);
    prep.y_data.add(h.y_range.max, ys);
    prep.has_data = true;
  }
  if (panel.heat_map) prep.color_range = heat_map_color_range(*panel.heat_map);
  for (const Marker& m : panel.markers) {
    if (m.orientation == Orientation::vertical)
      prep.x_data.add(m.value, xs);
    else
      prep.y_data.add(m.value, ys);
  }
  for (const Rectangle& r : panel.rectangles) {
    prep.x_data.add(r.x.min, xs);
    prep.x_data.add(r.x.max, xs);
    prep.y_data.add(r.y.min, ys);
    prep.y_data.add(r.y.max, ys);
  }
  for (std::size_t i = 0; i < panel.series.size(); ++i) {
    const Series& s = panel.series[i];
    if (!s.label.empty())
      prep.legend_entries.push_back({s.label, prep.series_colors[i], s.style, st.line_px(s.line_width), s.markers, false, 1.0});
  }
  for (std::size_t i = 0; i < panel.bands.size(); ++i) {
    const Band& b = panel.bands[i];
    if (!b.label.empty())
      prep.legend_entries.push_back({b.label, prep.band_colors[i], LineStyle::solid, 1, false, true, std::clamp(b.alpha, 0.0, 1.0)});
  }
  return prep;
}

cv::Mat occupancy_mask(const PreparedPanel& prep, const PanelGeometry& g, const Style& st, TextRenderer& text,
                       const std::vector<cv::Rect>& boxes) {
  cv::Mat mask(g.plot.height + 1, g.plot.width + 1, CV_8UC1, cv::Scalar::all(0));
  if (prep.panel->heat_map && prep.panel->heat_map->values.size() > 0) {
    mask.setTo(255);  // a legend on a heat map would hide part of it
    return mask;
  }
  draw_data(mask, prep, g, st, true, text, &boxes);
  for (const PlacedLabel& l : marker_labels(*prep.panel, g, st, text))
    cv::rectangle(mask, l.box - g.plot.tl(), cv::Scalar::all(255), cv::FILLED);
  return mask;
}

void draw_panel(cv::Mat& img, const PreparedPanel& prep, const PanelGeometry& g, const Style& st, TextRenderer& text) {
  const Panel& p = *prep.panel;
  cv::Mat roi = img(cv::Rect(g.plot.x, g.plot.y, g.plot.width + 1, g.plot.height + 1));
  if (p.heat_map) draw_heat_map(img, *p.heat_map, prep.color_range, g);
  if (p.grid && !p.heat_map) draw_grid(img, g, st);
  draw_data(roi, prep, g, st, false, text);
  if (!prep.has_data)
    text.draw(img, "no data", {g.plot.x + g.plot.width / 2, g.plot.y + g.plot.height / 2}, HAlign::center,
              VAlign::middle, st.label_font, Color{110, 110, 110});
  for (const PlacedLabel& l : marker_labels(p, g, st, text)) {
    // light text (a white marker over a heat map) on a dark backing, dark text on a light one
    const bool light = 0.299 * l.color.r + 0.587 * l.color.g + 0.114 * l.color.b > 160.0;
    fill_rect(img, cv::Rect(l.box.x - 2, l.box.y - 1, l.box.width + 4, l.box.height + 2),
              cv::Scalar::all(light ? 0 : 255), light ? 0.45 : 0.8);
    text.draw(img, l.text, l.box.tl(), HAlign::left, VAlign::top, st.tick_font, l.color);
  }
  draw_axes(img, p, g, st, text);
  if (p.heat_map) draw_color_bar(img, *p.heat_map, g, st, text);
  if (g.legend == LegendPlacement::outside_below)
    draw_legend_flow(img, prep.legend_entries, g.plot.x, g.plot.width, g.legend_row_top, st, text);
  else if (g.legend != LegendPlacement::hidden)
    draw_legend_box(img, prep.legend_entries, g.legend_box, st, text);
}

}  // namespace fftune::plot::internal
