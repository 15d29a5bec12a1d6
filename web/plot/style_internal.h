#pragma once
// Sizes of everything that is not data (fonts, ticks, gaps), derived from the figure size.
// Reference size 1000×600 px: 13 px tick labels, 14 px axis labels, 1.5 px series lines.
// Scale s = sqrt((w/1000)(h/600)) (geometric mean, so wide strips and tall columns both work),
// clamped to [0.5, 3]; fonts have a floor so that a 300×200 thumbnail stays readable.

#include <algorithm>
#include <cmath>

namespace fftune::plot::internal {

struct Style {
  double scale = 1.0;
  int tick_font = 13;          // tick labels, legend, marker labels
  int label_font = 14;         // axis labels, colour-bar label, "no data"
  int title_font = 15;         // panel titles
  int figure_title_font = 17;  // figure title (bold)
  int tick_length = 5;         // major ticks, outside the frame
  int minor_tick_length = 3;   // minor ticks of log axes
  int pad = 6;                 // generic gap
  int frame = 1;               // frame and tick thickness

  static Style for_size(int width_px, int height_px) {
    Style st;
    const double s = std::clamp(std::sqrt((width_px / 1000.0) * (height_px / 600.0)), 0.5, 3.0);
    auto scaled = [s](double base, int floor_px) { return std::max(floor_px, static_cast<int>(std::lround(base * s))); };
    st.scale = s;
    st.tick_font = scaled(13, 10);
    st.label_font = scaled(14, 11);
    st.title_font = scaled(15, 11);
    st.figure_title_font = scaled(17, 12);
    st.tick_length = scaled(5, 3);
    st.minor_tick_length = scaled(3, 2);
    st.pad = scaled(6, 3);
    st.frame = scaled(1, 1);
    return st;
  }

  // Visible pen width in px of a line whose width is given in px at the reference size.
  double line_px(double line_width) const { return std::max(1.0, line_width * scale); }
};

}  // namespace fftune::plot::internal
