#pragma once
// Heat maps: cell colours, the image under the plot area, and the colour bar.

#include <opencv2/core.hpp>

#include "web/plot/panel_internal.h"

namespace fftune::plot::internal {

// Colour limits: HeatMap::color_limits, else the finite (positive if log) values' min/max, widened
// if they coincide; [0, 1] (log: [1, 10]) if there is no such value.
Limits heat_map_color_range(const HeatMap& map);

// Fills the plot interior with the cells (nearest cell per pixel; pixels outside the grid untouched).
void draw_heat_map(cv::Mat& img, const HeatMap& map, const Limits& color_range, const PanelGeometry& geo);

// Gradient, frame, ticks and label of the colour bar at geo.color_bar.
void draw_color_bar(cv::Mat& img, const HeatMap& map, const PanelGeometry& geo, const Style& style, TextRenderer& text);

}  // namespace fftune::plot::internal
