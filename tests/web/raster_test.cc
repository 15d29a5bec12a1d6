// Strokes restricted to rectangles (web/plot/raster_internal.h, `only_in`), as the legend's
// occupancy mask draws a long series: inside the rectangles the same pixels are touched as by the
// whole stroke, for every pen width and line style, and outside them fewer lines are drawn.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

#include "web/plot/raster_internal.h"

namespace fftune::plot::internal {
namespace {

/// A dense noisy polyline across the image (what M4 decimation leaves of a 10⁵-point error), with
/// excursions beyond the image edges.
Polyline noisy_line(std::mt19937_64& rng, int width, int height) {
  std::normal_distribution<double> noise(0.0, height / 5.0);
  Polyline line;
  for (int k = 0; k < 4 * width; ++k) line.push_back({-20.0 + (width + 40.0) * k / (4.0 * width), height / 2.0 + noise(rng)});
  return line;
}

TEST(StrokeOnlyIn, TouchesTheSamePixelsInsideTheRectanglesAsTheWholeStroke) {
  std::mt19937_64 rng(42);
  const int W = 600, H = 400;
  int drawn_less = 0, cases = 0;
  for (const double width : {1.0, 1.6, 2.6, 3.6, 5.2, 8.0}) {
    for (const LineStyle style : {LineStyle::solid, LineStyle::dashed, LineStyle::dotted}) {
      std::vector<cv::Rect> boxes;
      for (int i = 0; i < 4; ++i) {
        const int w = 20 + static_cast<int>(rng() % 150), h = 10 + static_cast<int>(rng() % 100);
        boxes.push_back({static_cast<int>(rng() % (W - w)), static_cast<int>(rng() % (H - h)), w, h});
      }
      boxes.push_back({W - 130, 8, 122, 40});  // a legend's corners
      boxes.push_back({8, H - 48, 122, 40});
      const std::vector<Polyline> lines{noisy_line(rng, W, H), noisy_line(rng, W, H)};
      cv::Mat whole(H, W, CV_8UC1, cv::Scalar::all(0)), restricted(H, W, CV_8UC1, cv::Scalar::all(0));
      stroke_clipped(whole, lines, cv::Scalar::all(255), width, style);
      stroke_clipped(restricted, lines, cv::Scalar::all(255), width, style, &boxes);
      for (const cv::Rect& box : boxes) {
        cv::Mat a = whole(box) > 0, b = restricted(box) > 0, differ;
        cv::bitwise_xor(a, b, differ);
        EXPECT_EQ(cv::countNonZero(differ), 0) << "width " << width << " style " << static_cast<int>(style) << " box " << box;
      }
      if (style == LineStyle::dotted) continue;  // dots are drawn as discs, not restricted
      drawn_less += cv::countNonZero(restricted) < cv::countNonZero(whole);
      ++cases;
    }
  }
  EXPECT_EQ(drawn_less, cases);  // the restriction left lines out every time
}

}  // namespace
}  // namespace fftune::plot::internal
