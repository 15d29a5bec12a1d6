#pragma once
// Legends: a boxed list inside a plot corner, or a borderless row (wrapped) below the panel.

#include <opencv2/core.hpp>

#include <vector>

#include "web/plot/panel_internal.h"

namespace fftune::plot::internal {

// Size of the boxed, one-entry-per-row legend.
cv::Size legend_box_size(const std::vector<LegendEntry>& entries, const Style& style, TextRenderer& text);

// Height of the legend laid out in rows below a panel of the given width.
int legend_flow_height(const std::vector<LegendEntry>& entries, int width, const Style& style, TextRenderer& text);

// The legend box at an inside position (a corner or top/bottom centre; image coordinates), inset from the frame.
cv::Rect corner_box(LegendPlacement corner, const cv::Rect& plot, cv::Size size, const Style& style);

// The boxes choose_corner looks at, relative to the plot's top-left corner (as the occupancy mask).
std::vector<cv::Rect> corner_candidates(const cv::Rect& plot, cv::Size size, const Style& style);

// The inside position whose box covers the fewest data pixels of `occupancy` (plot-sized mask); ties
// go to upper right, upper left, lower left, lower right, upper centre, lower centre. Covering less
// than 0.3 % of the box counts as free. Returns outside_below if allow_outside and every position
// covers data or the box does not fit.
LegendPlacement choose_corner(const cv::Mat& occupancy, const cv::Rect& plot, cv::Size size, const Style& style,
                              bool allow_outside);

void draw_legend_box(cv::Mat& img, const std::vector<LegendEntry>& entries, const cv::Rect& box, const Style& style,
                     TextRenderer& text);

// Rows centred on [left, left + width), starting at `top`.
void draw_legend_flow(cv::Mat& img, const std::vector<LegendEntry>& entries, int left, int width, int top,
                      const Style& style, TextRenderer& text);

}  // namespace fftune::plot::internal
