#pragma once
// Low-level drawing on OpenCV images: clipping, dashed/dotted antialiased strokes, translucent fills.
// Coordinates are double pixels (pixel centres at integers); strokes go through cv::polylines with
// 4 fractional bits (LINE_AA), after clipping in double so far-away points cannot overflow int.

#include <opencv2/core.hpp>

#include <algorithm>
#include <vector>

#include "web/plot/plot.h"

namespace fftune::plot::internal {

using Polyline = std::vector<cv::Point2d>;

inline cv::Scalar to_bgr(Color c) { return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)}; }

// The parts of the polyline inside `box` (Liang–Barsky per segment); a polyline that leaves and
// re-enters the box becomes several pieces.
std::vector<Polyline> clip_polyline(const Polyline& line, const cv::Rect2d& box);

// Strokes the (already clipped) polylines with a pen `width_px` wide (fractional; the visible width,
// measured as ink per unit length). Dash lengths scale with the width; the dash phase runs on along
// each polyline so that patterns stay even across vertices.
//
// Why not cv::polylines(thickness): OpenCV's antialiased thick lines come out much wider than asked
// (thickness 1 → 1.35 px, 2 → 3.5 px, 3 and 4 → 5.5 px), too coarse for 1.5…4 px plot lines. We
// draw a few thickness-1 (or, for wide pens, thickness-2) antialiased passes offset by a fraction of a
// pixel instead, which gives any width in between.
//
// only_in: if given, segments whose pen cannot reach any of these rectangles (image coordinates)
// are left out. Every pass blends towards the colour, so a pixel that some segment touches stays
// touched whatever else is drawn: inside the rectangles, which pixels are touched (≠ background
// on a mask of 0s) is exactly as with every segment drawn; their shades may differ. For masks only.
void stroke(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, double width_px, LineStyle style,
            const std::vector<cv::Rect>* only_in = nullptr);

// Clips each polyline to the image (with a margin for the pen) and strokes it.
void stroke_clipped(cv::Mat& img, const std::vector<Polyline>& lines, const cv::Scalar& color, double width_px,
                    LineStyle style, const std::vector<cv::Rect>* only_in = nullptr);

// Fills polygons (antialiased edges) blended with opacity alpha ∈ [0, 1].
void fill_polygons(cv::Mat& img, const std::vector<Polyline>& polygons, const cv::Scalar& color, double alpha);

// Fills an axis-aligned rectangle blended with opacity alpha.
void fill_rect(cv::Mat& img, const cv::Rect& rect, const cv::Scalar& color, double alpha);

// Radius of the sample dots of a series drawn with the given pen width.
inline double marker_radius(double width_px) { return std::max(3.2, 2.0 * width_px); }

// Filled dots of the given radius (px, fractional) at the points (points outside the image are skipped).
void dots(cv::Mat& img, const Polyline& points, const cv::Scalar& color, double radius_px);

}  // namespace fftune::plot::internal
