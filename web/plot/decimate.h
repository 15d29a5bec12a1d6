#pragma once
/// @file
/// Look-preserving reduction of long polylines before rasterization.
///
/// Rule (the "M4" aggregation of Jugel et al., VLDB 2014): the points are split into maximal runs of
/// consecutive points that fall into the same pixel column (floor of the x pixel coordinate); of each
/// run only the first, the minimum-y, the maximum-y and the last point are kept, in their original
/// order. A line through the kept points covers the same pixels as the line through all points —
/// every column keeps its full vertical extent (a single-sample spike survives) and the segments
/// between columns join the true neighbouring samples. A 100 000-point series on a 1000-px-wide plot
/// is drawn from at most 4 000 points (2 000 for a monotone trend). Runs follow the point order, so
/// non-monotone x (an XY trajectory) is handled too, just with less reduction.

#include <opencv2/core.hpp>

#include <span>
#include <vector>

namespace fftune::plot {

/// M4 reduction of a polyline given in pixel coordinates (finite values; split at gaps first).
/// Returns the kept points in their original order; at most 4 per run, and never more than the input.
std::vector<cv::Point2d> decimate_min_max(std::span<const cv::Point2d> pixel_points);

/// The same reduction fed one point at a time, so that a long series never has to exist at full
/// resolution in pixel coordinates: add() the points of one run in order, then take().
class MinMaxDecimator {
 public:
  void add(const cv::Point2d& p);
  /// The kept points so far (the open column included); resets the decimator.
  std::vector<cv::Point2d> take();
  bool empty() const { return count_ == 0 && kept_.empty(); }

 private:
  void close_column();

  std::vector<cv::Point2d> kept_;
  double column_ = 0.0;
  std::size_t count_ = 0;  // points in the open column
  cv::Point2d first_, lowest_, highest_, last_;
  std::size_t lowest_at_ = 0, highest_at_ = 0;  // positions inside the column, for the original order
};

}  // namespace fftune::plot
