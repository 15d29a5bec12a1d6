#pragma once
// Low-level drawing on OpenCV images: clipping, dashed/dotted antialiased strokes, translucent fills.
// Coordinates are double pixels (pixel centres at integers); strokes go through cv::polylines with
// 4 fractional bits (LINE_AA), after clipping in double so far-away points cannot overflow int.

#include <opencv2/core.hpp>

#include <vector>

#include "web/plot/plot.h"

namespace fftune::plot::internal {

using Polyline = std::vector<cv::Point2d>;

inline cv::Scalar to_bgr(Color c) { return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)}; }

// The parts of the polyline inside `box` (Liang–Barsky per segment); a polyline that leaves and
// re-enters the box becomes several pieces.
std::vector<Polyline> clip_polyline(const Polyline& line, const cv::Rect2d& box);

// Strokes the (already clipped) polylines. Dash lengths scale with the thickness; the dash phase runs
// on along each polyline so that patterns stay even across vertices.
void stroke(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, int thickness, LineStyle style);

// Clips each polyline to the image (with a margin for the pen) and strokes it.
void stroke_clipped(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, int thickness,
                    LineStyle style);

// Fills polygons (antialiased edges) blended with opacity alpha ∈ [0, 1].
void fill_polygons(cv::Mat& img, const std::vector<Polyline>& polygons, const cv::Scalar& color, double alpha);

// Fills an axis-aligned rectangle blended with opacity alpha.
void fill_rect(cv::Mat& img, const cv::Rect& rect, const cv::Scalar& color, double alpha);

// Filled dots of the given radius (px) at the points (points outside the image are skipped).
void dots(cv::Mat& img, const Polyline& points, const cv::Scalar& color, int radius);

}  // namespace fftune::plot::internal
