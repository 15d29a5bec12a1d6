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

// legend_below_height[i] > 0 reserves that much room under panel i for its legend.
FigureGeometry layout_figure(const Figure& figure, const std::vector<PreparedPanel>& prepared, const Style& style,
                             const std::vector<int>& legend_below_height, TextRenderer& text);

}  // namespace fftune::plot::internal
