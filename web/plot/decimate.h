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

}  // namespace fftune::plot
