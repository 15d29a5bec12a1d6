#include "web/figures/error_figure.h"

#include <algorithm>

#include "core/metrics/metrics.h"
#include "web/figures/display_units.h"

namespace fftune::figures {

plot::Figure error_figure(const Signal& e, const ErrorFigureOptions& o) {
  plot::Figure f;
  f.width_px = o.width_px;
  f.height_px = o.height_px;
  f.title = o.title;
  f.share_x = true;
  const double max_abs = e.length() > 0 ? e.samples().cwiseAbs().maxCoeff() : 0.0;
  const DisplayUnit unit = display_unit(max_abs, o.output_unit);
  const Eigen::VectorXd t = e.times_s();
  const int window = std::max(1, std::min<int>(o.moving_window, static_cast<int>(std::max<Eigen::Index>(1, e.length()))));
  const Signal ma = moving_average(e, window);
  const Signal msd = moving_std(e, window);
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    plot::Panel p;
    const std::string name = c < static_cast<Eigen::Index>(o.channel_names.size()) ? o.channel_names[static_cast<std::size_t>(c)]
                             : e.channels() > 1 ? "channel " + std::to_string(c)
                                                : "";
    p.y_label = (name.empty() ? std::string("error") : name + " error") + " (" + unit.unit + ")";
    p.x_label = "time (s)";
    plot::Band band;
    band.label = "MA ± MSD (" + std::to_string(window) + " samples)";
    band.x = t;
    band.lower = (ma.samples().col(c) - msd.samples().col(c)) * unit.scale;
    band.upper = (ma.samples().col(c) + msd.samples().col(c)) * unit.scale;
    band.color = plot::rgb(0xFF7F0E);
    band.alpha = 0.3;
    p.bands.push_back(band);
    plot::Series s;
    s.label = "e";
    s.x = t;
    s.y = e.samples().col(c) * unit.scale;
    s.color = plot::rgb(0x1F77B4);
    s.line_width = 1.2;
    p.series.push_back(s);
    plot::Series m;
    m.label = "MA";
    m.x = t;
    m.y = ma.samples().col(c) * unit.scale;
    m.color = plot::rgb(0xD62728);
    m.line_width = 1.2;
    p.series.push_back(m);
    plot::Marker zero;
    zero.orientation = plot::Orientation::horizontal;
    zero.value = 0.0;
    zero.color = plot::rgb(0x808080);
    zero.style = plot::LineStyle::solid;
    zero.line_width = 0.8;
    p.markers.push_back(zero);
    f.panels.push_back(std::move(p));
  }
  return f;
}

}  // namespace fftune::figures
