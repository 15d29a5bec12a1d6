#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "web/plot/raster_internal.h"

namespace fftune::plot::internal {
namespace {

constexpr int kShift = 4;  // fractional bits of the coordinates handed to OpenCV
constexpr double kOne = 1 << kShift;

cv::Point fixed(const cv::Point2d& p) { return {static_cast<int>(std::lround(p.x * kOne)), static_cast<int>(std::lround(p.y * kOne))}; }

std::vector<cv::Point> fixed(const Polyline& line) {
  std::vector<cv::Point> out;
  out.reserve(line.size());
  for (const cv::Point2d& p : line) out.push_back(fixed(p));
  return out;
}

// Liang–Barsky: the parameter interval [t0, t1] ⊂ [0, 1] of a + t(b − a) inside the box.
bool clip_segment(const cv::Point2d& a, const cv::Point2d& b, const cv::Rect2d& box, double& t0, double& t1) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - box.x, box.x + box.width - a.x, a.y - box.y, box.y + box.height - a.y};
  t0 = 0.0;
  t1 = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0)
      t0 = std::max(t0, r);
    else
      t1 = std::min(t1, r);
  }
  return t0 <= t1;
}

// Sutherland–Hodgman clip of a polygon against one half-plane of the box.
Polyline clip_half_plane(const Polyline& poly, int edge, const cv::Rect2d& box) {
  auto inside = [&](const cv::Point2d& p) {
    switch (edge) {
      case 0: return p.x >= box.x;
      case 1: return p.x <= box.x + box.width;
      case 2: return p.y >= box.y;
      default: return p.y <= box.y + box.height;
    }
  };
  auto cross = [&](const cv::Point2d& a, const cv::Point2d& b) {
    double t = 0.0;
    switch (edge) {
      case 0: t = (box.x - a.x) / (b.x - a.x); break;
      case 1: t = (box.x + box.width - a.x) / (b.x - a.x); break;
      case 2: t = (box.y - a.y) / (b.y - a.y); break;
      default: t = (box.y + box.height - a.y) / (b.y - a.y); break;
    }
    return a + (b - a) * t;
  };
  Polyline out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const cv::Point2d& cur = poly[i];
    const cv::Point2d& prev = poly[(i + poly.size() - 1) % poly.size()];
    if (inside(cur)) {
      if (!inside(prev)) out.push_back(cross(prev, cur));
      out.push_back(cur);
    } else if (inside(prev)) {
      out.push_back(cross(prev, cur));
    }
  }
  return out;
}

cv::Rect2d image_box(const cv::Mat& img, double margin) {
  return {-margin, -margin, img.cols - 1 + 2 * margin, img.rows - 1 + 2 * margin};
}

}  // namespace

std::vector<Polyline> clip_polyline(const Polyline& line, const cv::Rect2d& box) {
  std::vector<Polyline> pieces;
  Polyline current;
  auto flush = [&] {
    if (current.size() >= 2) pieces.push_back(std::move(current));
    current.clear();
  };
  for (std::size_t i = 1; i < line.size(); ++i) {
    const cv::Point2d a = line[i - 1];
    const cv::Point2d b = line[i];
    double t0 = 0.0;
    double t1 = 1.0;
    if (!clip_segment(a, b, box, t0, t1)) {
      flush();
      continue;
    }
    if (current.empty() || t0 > 0.0) {
      flush();
      current.push_back(a + (b - a) * t0);
    }
    current.push_back(a + (b - a) * t1);
    if (t1 < 1.0) flush();
  }
  flush();
  return pieces;
}

namespace {

// How a pen of a given visible width is drawn with OpenCV's antialiased lines.
struct PenPasses {
  int thickness = 1;
  std::vector<cv::Point2d> offsets{{0.0, 0.0}};
};

PenPasses pen_passes(double width_px) {
  // Visible widths of one antialiased OpenCV pass (ink per unit length, averaged over directions).
  constexpr double kThin = 1.33;   // thickness 1
  constexpr double kThick = 3.38;  // thickness 2 (3 and 4 jump to 5.5 px)
  // Spreading the centre pass plus four passes shifted by ±h in x and in y widens the union by
  // about kSpread·h (measured, all directions averaged; the union is taken with max(), so
  // antialiased edges do not pile up).
  constexpr double kSpread = 1.7;
  PenPasses pen;
  if (width_px < kThin + 0.15) return pen;
  pen.thickness = width_px < kThick ? 1 : 2;
  const double base = pen.thickness == 1 ? kThin : kThick;
  const double h = std::min((width_px - base) / kSpread, 0.9 * base);  // keep passes overlapping
  if (h > 0.05) pen.offsets = {{0.0, 0.0}, {-h, 0.0}, {h, 0.0}, {0.0, -h}, {0.0, h}};
  return pen;
}

std::vector<std::vector<cv::Point>> fixed_lines(const std::vector<Polyline>& lines, const cv::Point2d& shift) {
  std::vector<std::vector<cv::Point>> pts(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i)
    for (const cv::Point2d& p : lines[i]) pts[i].push_back(fixed(p + shift));
  return pts;
}

// Every pixel a pass draws lies within this distance of its segment (pen offsets ≤ 3.1 px,
// thickness ≤ 2, antialiasing); draw_passes' region relies on it too.
constexpr double kPenReach = 8.0;

// The runs of segments of `lines` that come within kPenReach of a rectangle of `only_in`.
std::vector<Polyline> segments_near(const std::vector<Polyline>& lines, const std::vector<cv::Rect>& only_in) {
  std::vector<Polyline> kept;
  for (const Polyline& line : lines) {
    Polyline run;
    for (std::size_t k = 1; k < line.size(); ++k) {
      const cv::Point2d& a = line[k - 1];
      const cv::Point2d& b = line[k];
      const double x0 = std::min(a.x, b.x) - kPenReach, x1 = std::max(a.x, b.x) + kPenReach;
      const double y0 = std::min(a.y, b.y) - kPenReach, y1 = std::max(a.y, b.y) + kPenReach;
      bool near = false;
      for (const cv::Rect& r : only_in) near = near || (x1 >= r.x && x0 <= r.x + r.width && y1 >= r.y && y0 <= r.y + r.height);
      if (near) {
        if (run.empty()) run.push_back(a);
        run.push_back(b);
      } else if (!run.empty()) {
        kept.push_back(std::move(run));
        run.clear();
      }
    }
    if (!run.empty()) kept.push_back(std::move(run));
  }
  return kept;
}

void draw_passes(cv::Mat& img, const std::vector<Polyline>& all_lines, const cv::Scalar& color, const PenPasses& pen,
                 const std::vector<cv::Rect>* only_in) {
  if (all_lines.empty()) return;
  std::vector<Polyline> near;
  if (only_in != nullptr) near = segments_near(all_lines, *only_in);
  const std::vector<Polyline>& lines = only_in != nullptr ? near : all_lines;
  if (lines.empty()) return;
  if (pen.offsets.size() == 1) {
    cv::polylines(img, fixed_lines(lines, pen.offsets.front()), false, color, pen.thickness, cv::LINE_AA, kShift);
    return;
  }
  // Several passes: take their union as coverage (max), then blend the colour in once.
  // The region (and so every pass's origin) is that of all the lines, drawn or not.
  cv::Rect region;
  for (const Polyline& l : all_lines)
    for (const cv::Point2d& p : l) {
      const cv::Rect px(static_cast<int>(std::floor(p.x)) - 8, static_cast<int>(std::floor(p.y)) - 8, 17, 17);
      region = region.empty() ? px : (region | px);
    }
  region &= cv::Rect(0, 0, img.cols, img.rows);
  if (region.empty()) return;
  const cv::Point2d origin(region.x, region.y);
  cv::Mat coverage(region.size(), CV_8UC1, cv::Scalar::all(0));
  cv::Mat pass(region.size(), CV_8UC1);
  for (const cv::Point2d& offset : pen.offsets) {
    pass.setTo(0);
    cv::polylines(pass, fixed_lines(lines, offset - origin), false, cv::Scalar::all(255), pen.thickness, cv::LINE_AA, kShift);
    cv::max(coverage, pass, coverage);
  }
  cv::Mat target = img(region);
  const int channels = target.channels();
  for (int r = 0; r < region.height; ++r) {
    const auto* a = coverage.ptr<std::uint8_t>(r);
    auto* px = target.ptr<std::uint8_t>(r);
    for (int c = 0; c < region.width; ++c) {
      if (a[c] == 0) continue;
      const double t = a[c] / 255.0;
      for (int k = 0; k < channels; ++k) {
        std::uint8_t& v = px[c * channels + k];
        v = cv::saturate_cast<std::uint8_t>(v + (color[k] - v) * t);
      }
    }
  }
}

}  // namespace

void stroke(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, double width_px, LineStyle style,
            const std::vector<cv::Rect>* only_in) {
  const PenPasses pen = pen_passes(width_px);
  if (style == LineStyle::solid) {
    draw_passes(img, lines, color, pen, only_in);
    return;
  }
  // Walk the arc length: "on" stretches become dashes (or dot centres), "off" stretches are skipped.
  const double w = std::max(1.0, width_px);
  const bool dotted = style == LineStyle::dotted;
  const double on = dotted ? 0.0 : 3.5 * w + 2.5;
  const double period = dotted ? 2.2 * w + 2.0 : on + 2.0 * w + 2.5;
  std::vector<Polyline> dashes;
  Polyline dots_at;
  Polyline dash;
  double phase = 0.0;
  auto flush = [&] {
    if (dash.size() >= 2) dashes.push_back(dash);
    dash.clear();
  };
  for (const Polyline& line : lines) {
    for (std::size_t k = 1; k < line.size(); ++k) {
      const cv::Point2d p = line[k - 1];
      const cv::Point2d d = line[k] - p;
      const double length = std::hypot(d.x, d.y);
      if (length <= 0.0) continue;
      double s = 0.0;
      while (s < length) {
        if (dotted) {
          if (phase == 0.0) dots_at.push_back(p + d * (s / length));
          const double take = std::min(period - phase, length - s);
          s += take;
          phase += take;
          if (phase >= period - 1e-9) phase = 0.0;
        } else if (phase < on) {
          if (dash.empty()) dash.push_back(p + d * (s / length));
          const double take = std::min(on - phase, length - s);
          s += take;
          phase += take;
          dash.push_back(p + d * (s / length));
          if (phase >= on - 1e-9) flush();
        } else {
          const double take = std::min(period - phase, length - s);
          s += take;
          phase += take;
          if (phase >= period - 1e-9) phase = 0.0;
        }
      }
    }
    flush();
  }
  draw_passes(img, dashes, color, pen, only_in);
  dots(img, dots_at, color, std::max(0.6, 0.5 * width_px));
}

void stroke_clipped(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, double width_px,
                    LineStyle style, const std::vector<cv::Rect>* only_in) {
  const cv::Rect2d box = image_box(img, width_px + 2.0);
  std::vector<Polyline> clipped;
  for (const Polyline& l : lines)
    for (Polyline& piece : clip_polyline(l, box)) clipped.push_back(std::move(piece));
  stroke(img, clipped, color, width_px, style, only_in);
}

void fill_polygons(cv::Mat& img, const std::vector<Polyline>& polygons, const cv::Scalar& color, double alpha) {
  const cv::Rect2d box = image_box(img, 2.0);
  std::vector<Polyline> clipped_polygons;
  cv::Rect bounds;
  for (const Polyline& poly : polygons) {
    Polyline clipped = poly;
    for (int edge = 0; edge < 4 && clipped.size() >= 3; ++edge) clipped = clip_half_plane(clipped, edge, box);
    if (clipped.size() < 3) continue;
    for (const cv::Point2d& p : clipped) {
      const cv::Rect px(static_cast<int>(std::floor(p.x)) - 1, static_cast<int>(std::floor(p.y)) - 1, 3, 3);
      bounds = bounds.empty() ? px : (bounds | px);
    }
    clipped_polygons.push_back(std::move(clipped));
  }
  bounds &= cv::Rect(0, 0, img.cols, img.rows);
  if (clipped_polygons.empty() || bounds.empty()) return;
  // Work on the bounding region only (cheap translucency); points relative to it.
  std::vector<std::vector<cv::Point>> pts;
  const cv::Point2d origin(bounds.x, bounds.y);
  for (Polyline& poly : clipped_polygons) {
    for (cv::Point2d& p : poly) p -= origin;
    pts.push_back(fixed(poly));
  }
  cv::Mat region = img(bounds);
  if (alpha >= 1.0) {
    cv::fillPoly(region, pts, color, cv::LINE_AA, kShift);
    return;
  }
  cv::Mat layer = region.clone();
  cv::fillPoly(layer, pts, color, cv::LINE_AA, kShift);
  cv::addWeighted(layer, alpha, region, 1.0 - alpha, 0.0, region);
}

void fill_rect(cv::Mat& img, const cv::Rect& rect, const cv::Scalar& color, double alpha) {
  const cv::Rect r = rect & cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat region = img(r);
  if (alpha >= 1.0) {
    region.setTo(color);
    return;
  }
  const cv::Mat layer(region.size(), region.type(), color);
  cv::addWeighted(layer, alpha, region, 1.0 - alpha, 0.0, region);
}

void dots(cv::Mat& img, const Polyline& points, const cv::Scalar& color, double radius_px) {
  // OpenCV's antialiased discs come out about half a pixel larger in radius than asked.
  const int r = static_cast<int>(std::lround(std::max(0.25, radius_px - 0.45) * kOne));
  for (const cv::Point2d& p : points) {
    if (p.x < -radius_px || p.y < -radius_px || p.x > img.cols + radius_px || p.y > img.rows + radius_px) continue;
    cv::circle(img, fixed(p), r, color, cv::FILLED, cv::LINE_AA, kShift);
  }
}

}  // namespace fftune::plot::internal
