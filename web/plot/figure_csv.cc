// figure_csv: the data behind a figure, for the "data" link of every report figure.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "web/plot/csv_cell.h"
#include "web/plot/plot.h"

namespace fftune::plot {
namespace {

constexpr Eigen::Index kMaxHeatMapCells = 100000;

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

std::string figure_csv(const Figure& figure) {
  std::string csv = "panel,x_label,y_label,series,x,y,value\n";
  for (std::size_t pi = 0; pi < figure.panels.size(); ++pi) {
    const Panel& p = figure.panels[pi];
    // A shared x axis is labelled on the bottom panel only; every row names it.
    const std::string& x_label = p.x_label.empty() && figure.share_x ? figure.panels.back().x_label : p.x_label;
    const std::string prefix = std::to_string(pi) + "," + csv_cell(x_label) + "," + csv_cell(p.y_label) + ",";
    auto add_rows = [&](const std::string& name, const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
      const std::string head = prefix + csv_cell(name) + ",";
      for (Eigen::Index k = 0; k < std::min(x.size(), y.size()); ++k) {
        if (!std::isfinite(x(k)) || !std::isfinite(y(k))) continue;
        csv += head + number(x(k)) + "," + number(y(k)) + ",\n";
      }
    };
    for (std::size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      add_rows(s.label.empty() ? "series " + std::to_string(si) : s.label, s.x, s.y);
    }
    for (std::size_t bi = 0; bi < p.bands.size(); ++bi) {
      const Band& b = p.bands[bi];
      const std::string name = b.label.empty() ? "band " + std::to_string(bi) : b.label;
      add_rows(name + " (lower)", b.x, b.lower);
      add_rows(name + " (upper)", b.x, b.upper);
    }
    for (const Marker& m : p.markers) {
      const std::string v = number(m.value);
      csv += prefix + csv_cell("marker: " + m.label) + "," + (m.orientation == Orientation::vertical ? v + ",," : "," + v + ",") + "\n";
    }
    if (p.heat_map) {
      // Maps larger than kMaxHeatMapCells are averaged over f × f blocks (f the smallest factor
      // that fits), so that a Wigner–Ville map stays a download, not a hundred megabytes.
      const HeatMap& h = *p.heat_map;
      const Eigen::Index rows = h.values.rows(), cols = h.values.cols();
      Eigen::Index f = 1;
      while ((rows / f) * (cols / f) > kMaxHeatMapCells) ++f;
      const Eigen::Index nr = std::max<Eigen::Index>(1, rows / f), nc = std::max<Eigen::Index>(1, cols / f);
      const double dx = (h.x_range.max - h.x_range.min) / static_cast<double>(cols) * static_cast<double>(f);
      const double dy = (h.y_range.max - h.y_range.min) / static_cast<double>(rows) * static_cast<double>(f);
      const std::string name = "heat map" + (h.color_label.empty() ? std::string() : ": " + h.color_label) +
                               (f > 1 ? " (" + std::to_string(f) + "×" + std::to_string(f) + " block means)" : "");
      const std::string head = prefix + csv_cell(name) + ",";
      for (Eigen::Index i = 0; i < nr; ++i)
        for (Eigen::Index j = 0; j < nc; ++j) {
          double sum = 0.0;
          int n = 0;
          for (Eigen::Index a = i * f; a < std::min(rows, (i + 1) * f); ++a)
            for (Eigen::Index b = j * f; b < std::min(cols, (j + 1) * f); ++b)
              if (std::isfinite(h.values(a, b))) sum += h.values(a, b), ++n;
          if (n == 0) continue;
          csv += head + number(h.x_range.min + (static_cast<double>(j) + 0.5) * dx) + "," +
                 number(h.y_range.min + (static_cast<double>(i) + 0.5) * dy) + "," + number(sum / n) + "\n";
        }
    }
  }
  return csv;
}

}  // namespace fftune::plot
