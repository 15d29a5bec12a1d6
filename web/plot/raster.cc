#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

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

void stroke(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, int thickness, LineStyle style) {
  if (style == LineStyle::solid) {
    std::vector<std::vector<cv::Point>> pts;
    pts.reserve(lines.size());
    for (const Polyline& l : lines) pts.push_back(fixed(l));
    if (!pts.empty()) cv::polylines(img, pts, false, color, thickness, cv::LINE_AA, kShift);
    return;
  }
  // Walk the arc length: "on" stretches become dashes (or dot centres), "off" stretches are skipped.
  const bool dotted = style == LineStyle::dotted;
  const double on = dotted ? 0.0 : 3.5 * thickness + 3.0;
  const double period = dotted ? 2.0 * thickness + 2.5 : on + 2.0 * thickness + 3.0;
  std::vector<std::vector<cv::Point>> dashes;
  Polyline dots_at;
  Polyline dash;
  double phase = 0.0;
  auto flush = [&] {
    if (dash.size() >= 2) dashes.push_back(fixed(dash));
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
  if (!dashes.empty()) cv::polylines(img, dashes, false, color, thickness, cv::LINE_AA, kShift);
  const int radius = static_cast<int>(std::lround(std::max(0.9, 0.65 * thickness) * kOne));
  for (const cv::Point2d& c : dots_at) cv::circle(img, fixed(c), radius, color, cv::FILLED, cv::LINE_AA, kShift);
}

void stroke_clipped(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, int thickness,
                    LineStyle style) {
  const cv::Rect2d box = image_box(img, thickness + 2.0);
  std::vector<Polyline> clipped;
  for (const Polyline& l : lines)
    for (Polyline& piece : clip_polyline(l, box)) clipped.push_back(std::move(piece));
  stroke(img, clipped, color, thickness, style);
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

void dots(cv::Mat& img, const Polyline& points, const cv::Scalar& color, int radius) {
  for (const cv::Point2d& p : points) {
    if (p.x < -radius || p.y < -radius || p.x > img.cols + radius || p.y > img.rows + radius) continue;
    cv::circle(img, fixed(p), radius * static_cast<int>(kOne), color, cv::FILLED, cv::LINE_AA, kShift);
  }
}

}  // namespace fftune::plot::internal
