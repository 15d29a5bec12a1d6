#include "web/plot/decimate.h"

#include <cmath>
#include <cstddef>

namespace fftune::plot {

std::vector<cv::Point2d> decimate_min_max(std::span<const cv::Point2d> pixel_points) {
  std::vector<cv::Point2d> kept;
  const std::size_t n = pixel_points.size();
  kept.reserve(std::min<std::size_t>(n, 4096));
  std::size_t begin = 0;
  while (begin < n) {
    const double column = std::floor(pixel_points[begin].x);
    std::size_t end = begin + 1;
    std::size_t lowest = begin;
    std::size_t highest = begin;
    while (end < n && std::floor(pixel_points[end].x) == column) {
      if (pixel_points[end].y < pixel_points[lowest].y) lowest = end;
      if (pixel_points[end].y > pixel_points[highest].y) highest = end;
      ++end;
    }
    const std::size_t last = end - 1;
    // first, the two extremes in index order, last — each at most once
    const std::size_t a = std::min(lowest, highest);
    const std::size_t b = std::max(lowest, highest);
    kept.push_back(pixel_points[begin]);
    if (a != begin) kept.push_back(pixel_points[a]);
    if (b != a && b != begin) kept.push_back(pixel_points[b]);
    if (last != b && last != a && last != begin) kept.push_back(pixel_points[last]);
    begin = end;
  }
  return kept;
}

}  // namespace fftune::plot
