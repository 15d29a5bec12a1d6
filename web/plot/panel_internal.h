#pragma once
// A panel on its way to pixels: the resolved inputs (PreparedPanel: colours, data ranges, tick rules,
// legend entries) and where layout put it (PanelGeometry). Drawing is in panel.cc.

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "web/plot/axis_internal.h"
#include "web/plot/plot.h"
#include "web/plot/style_internal.h"
#include "web/plot/text_internal.h"

namespace fftune::plot::internal {

struct LegendEntry {
  std::string label;
  Color color;
  LineStyle style = LineStyle::solid;
  double width_px = 1.0;  // pen width of the line sample
  bool markers = false;
  bool band = false;      // a filled swatch instead of a line sample
  double alpha = 1.0;     // swatch opacity
};

struct PreparedPanel {
  const Panel* panel = nullptr;
  std::vector<Color> series_colors;     // one per panel->series
  std::vector<Color> band_colors;       // one per panel->bands
  std::vector<Color> rectangle_colors;  // one per panel->rectangles
  Extent x_data;                        // for auto limits (on the panel's x scale)
  Extent y_data;                        // for auto limits; only samples inside fixed x limits
  bool has_data = false;                // something to draw besides markers and rectangles
  TickRule x_rule = TickRule::plain;    // resolved tick rules
  TickRule y_rule = TickRule::plain;
  Limits color_range;                   // heat map colour limits (if heat map)
  std::vector<LegendEntry> legend_entries;
  // The series' and bands' decimated pixel polylines (panel.cc), made on first use and kept for
  // the geometry they were made for: the occupancy mask and the panel draw the same data.
  struct Lines;
  mutable std::shared_ptr<const Lines> lines;
};

// Resolves colours (palette cycle for unset ones), data extents and tick rules.
// visible_x: the x limits that will be used if fixed (own or shared), to fit y to what is visible.
PreparedPanel prepare_panel(const Panel& panel, const Style& style, const std::optional<Limits>& visible_x);

struct PanelGeometry {
  cv::Rect plot;                        // frame rectangle; lines on its boundary
  AxisModel x;                          // mapped to image pixels
  AxisModel y;
  bool x_tick_labels = true;            // false for upper panels of a shared-x figure
  std::string x_label;                  // as drawn (with multiplier); empty = none
  std::string y_label;
  int x_tick_label_top = 0;             // top of the x tick-label row
  int x_label_top = 0;
  int y_label_center_x = 0;
  int title_bottom = 0;                 // bottom of the panel title's text box
  int legend_row_top = 0;               // top of the outside legend row (under the x labels, or above the plot)
  std::optional<cv::Rect> color_bar;    // gradient frame
  AxisModel color_axis;                 // colour-bar ticks, mapped to the bar's pixels
  std::string color_label;
  int color_label_center_x = 0;
  LegendPlacement legend = LegendPlacement::hidden;  // resolved: a corner, outside_below or hidden
  cv::Rect legend_box;                  // if legend is not hidden
};

// Draws everything of one panel except the figure title.
void draw_panel(cv::Mat& img, const PreparedPanel& prep, const PanelGeometry& geo, const Style& style,
                TextRenderer& text);

// Plot-area-sized 8-bit mask of what the data covers (lines, bands, marker labels, rectangles,
// heat map), for legend placement: which pixels are covered is exact inside `boxes` (plot-local,
// the legend's candidate positions); outside them the series' lines may be left out (a 10⁵-point
// series is drawn only where it can reach a box, see stroke).
cv::Mat occupancy_mask(const PreparedPanel& prep, const PanelGeometry& geo, const Style& style, TextRenderer& text,
                       const std::vector<cv::Rect>& boxes);

}  // namespace fftune::plot::internal
