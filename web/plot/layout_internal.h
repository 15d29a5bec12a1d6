#pragma once
// Figure layout: figure title, panel stacking by height ratio, margins from the measured tick labels,
// colour bars and legends below, so that nothing overlaps. All panels share the left and right edges
// of their plot areas (shared x axes line up; separate ones look tidy).

#include <vector>

#include "web/plot/panel_internal.h"

namespace fftune::plot::internal {

struct FigureGeometry {
  int title_top = 0;                    // top of the figure-title text box
  int title_center_x = 0;
  std::vector<PanelGeometry> panels;
};

// legend_outside_height[i] > 0 reserves that much room for panel i's legend row: under its x labels,
// or right above its plot area for the upper panels of a shared-x stack.
// Throws InvalidArgument("height_px" / "width_px") when the figure is too small for its panels and
// their labels (at least 20 px of plot area each way).
FigureGeometry layout_figure(const Figure& figure, const std::vector<PreparedPanel>& prepared, const Style& style,
                             const std::vector<int>& legend_outside_height, TextRenderer& text);

}  // namespace fftune::plot::internal
