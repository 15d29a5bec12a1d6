#include "web/figures/ilc_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "web/figures/display_units.h"

namespace fftune::figures {
namespace {

plot::Figure base(const std::string& title, FigureSize size) {
  plot::Figure f;
  f.width_px = size.width_px;
  f.height_px = size.height_px;
  f.title = title;
  return f;
}

std::string fmt(double x, const char* format = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}


}  // namespace

std::vector<std::string> output_names(int outputs) {
  if (outputs == 1) return {""};
  if (outputs == 3) return {"X", "Y", "Z"};
  std::vector<std::string> n;
  for (int i = 0; i < outputs; ++i) n.push_back("channel " + std::to_string(i));
  return n;
}

plot::Figure convergence_figure(const std::vector<IlcIteration>& history, const std::string& unit, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "iteration";
  p.x_ticks = plot::TickRule::integer;
  p.y_scale = plot::Scale::log10;
  double peak = 0.0;
  for (const auto& h : history) peak = std::max(peak, h.max_abs.maxCoeff());
  const DisplayUnit du = display_unit(peak, unit);
  p.y_label = "error (" + du.unit + ")";
  if (!history.empty()) {
    const Eigen::Index channels = history.front().rms.size();
    const auto names = output_names(static_cast<int>(channels));
    const Eigen::Index n = static_cast<Eigen::Index>(history.size());
    for (Eigen::Index c = 0; c < channels; ++c) {
      Eigen::VectorXd it(n), rms(n), mx(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        it(i) = history[static_cast<std::size_t>(i)].iteration;
        rms(i) = history[static_cast<std::size_t>(i)].rms(c) * du.scale;
        mx(i) = history[static_cast<std::size_t>(i)].max_abs(c) * du.scale;
      }
      const std::string suffix = names[static_cast<std::size_t>(c)].empty() ? "" : " " + names[static_cast<std::size_t>(c)];
      const plot::Color color = plot::palette_color(static_cast<std::size_t>(c));
      p.series.push_back({"RMS" + suffix, it, rms, color, plot::LineStyle::solid, 1.8, true});
      p.series.push_back({"max |e|" + suffix, it, mx, color, plot::LineStyle::dashed, 1.5, true});
    }
  }
  f.panels.push_back(std::move(p));
  return f;
}

plot::Figure compare_errors_figure(const std::vector<Curve>& errors, const std::string& unit, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  if (errors.empty()) return f;
  double peak = 0.0;
  for (const auto& c : errors) peak = std::max(peak, c.signal.length() ? c.signal.samples().cwiseAbs().maxCoeff() : 0.0);
  const DisplayUnit du = display_unit(peak, unit);
  const Eigen::Index channels = errors.front().signal.channels();
  const auto names = output_names(static_cast<int>(channels));
  for (Eigen::Index c = 0; c < channels; ++c) {
    plot::Panel p;
    p.x_label = "time (s)";
    const std::string& name = names[static_cast<std::size_t>(c)];
    p.y_label = (name.empty() ? std::string("error") : name + " error") + " (" + du.unit + ")";
    for (std::size_t i = 0; i < errors.size(); ++i) {
      const Signal& e = errors[i].signal;
      plot::Series s{errors[i].label, e.times_s(), e.samples().col(c) * du.scale, errors[i].colour(), plot::LineStyle::solid,
                     i + 1 == errors.size() ? 1.6 : 1.2, false};
      p.series.push_back(std::move(s));
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

plot::Figure feedforward_figure(const Signal& u, const std::string& input_unit, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  const double peak = u.length() ? u.samples().cwiseAbs().maxCoeff() : 0.0;
  const DisplayUnit du = display_unit(peak, input_unit.empty() ? "u" : input_unit);
  const auto names = output_names(static_cast<int>(u.channels()));
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    plot::Panel p;
    p.x_label = "time (s)";
    const std::string& name = names[static_cast<std::size_t>(c)];
    p.y_label = (name.empty() ? std::string("feedforward") : "input " + std::to_string(c)) + " (" + du.unit + ")";
    p.series.push_back({"", u.times_s(), u.samples().col(c) * du.scale, plot::method_color("ilc"), plot::LineStyle::solid, 1.4, false});
    f.panels.push_back(std::move(p));
  }
  return f;
}

plot::Figure contour_figure(const Signal& r, const std::vector<Curve>& outputs, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  if (r.channels() < 2) return f;
  plot::Panel whole, zoom;
  whole.x_label = "X (µm)";
  whole.y_label = "Y (µm)";
  zoom = whole;
  whole.title = "X–Y plane";
  // The sharpest corner: the largest second difference of the reference.
  Eigen::Index corner = 1;
  double sharpest = -1.0;
  for (Eigen::Index k = 1; k + 1 < r.length(); ++k) {
    const double a = (r.samples().row(k + 1) - 2.0 * r.samples().row(k) + r.samples().row(k - 1)).norm();
    if (a > sharpest) {
      sharpest = a;
      corner = k;
    }
  }
  const Eigen::Index half = std::max<Eigen::Index>(6, r.length() / 150);
  const Eigen::Index a = std::max<Eigen::Index>(0, corner - half), b = std::min<Eigen::Index>(r.length(), corner + half + 1);
  zoom.title = "corner at " + fmt(static_cast<double>(corner) * r.sample_time_s() * 1e3, "%.1f") + " ms";
  auto add = [&](const std::string& label, const std::string& method, const Signal& y, bool markers) {
    const plot::Color color = plot::method_color(method);
    whole.series.push_back({label, y.samples().col(0) * 1e6, y.samples().col(1) * 1e6, color, plot::LineStyle::solid, 1.2, false});
    zoom.series.push_back({label, y.samples().col(0).segment(a, b - a) * 1e6, y.samples().col(1).segment(a, b - a) * 1e6, color,
                           plot::LineStyle::solid, 1.2, markers});
  };
  add("reference", "reference", r, false);
  for (const auto& c : outputs) add(c.label, c.method, c.signal, true);
  zoom.legend = plot::LegendPlacement::hidden;
  f.panels.push_back(std::move(whole));
  f.panels.push_back(std::move(zoom));
  f.height_ratios = {1.6, 1.0};
  return f;
}

plot::Figure bandwidth_search_figure(const std::vector<SearchStepView>& steps, double max_convergent_hz, const std::string& unit,
                                     const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "iteration";
  p.x_ticks = plot::TickRule::integer;
  p.y_scale = plot::Scale::log10;
  double peak = 0.0;
  for (const auto& s : steps) {
    for (double v : s.rms) peak = std::max(peak, v);
  }
  const DisplayUnit du = display_unit(peak, unit);
  p.y_label = "RMS error (" + du.unit + ")";
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& s = steps[i];
    const Eigen::Index n = static_cast<Eigen::Index>(s.rms.size());
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1));
    Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(s.rms.data(), n) * du.scale;
    p.series.push_back({fmt(s.bandwidth_hz, "%.0f") + " Hz" + (s.converged ? "" : " (diverged)"), x, y, plot::palette_color(i),
                        s.converged ? plot::LineStyle::solid : plot::LineStyle::dashed, 1.6, true});
  }
  if (max_convergent_hz > 0) p.title = "highest convergent bandwidth Ω*_LTI = " + fmt(max_convergent_hz, "%.0f") + " Hz";
  f.panels.push_back(std::move(p));
  return f;
}

plot::Figure wvtf_figure(const std::vector<Signal>& maps, const std::vector<DetectedSegment>& segments, double lti_bandwidth_hz,
                         double nyquist_hz, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  const auto names = output_names(static_cast<int>(maps.size()));
  for (std::size_t c = 0; c < maps.size(); ++c) {
    const Signal& m = maps[c];
    plot::Panel p;
    p.x_label = "time (s)";
    p.y_label = (names[c].empty() ? std::string("") : names[c] + " ") + "frequency (Hz)";
    plot::HeatMap h;
    // values: rows = frequency bins (bottom = 0 Hz), cols = time.
    const Eigen::MatrixXd positive = m.samples().transpose().cwiseMax(0.0);
    const double top = positive.maxCoeff();
    h.values = positive;
    h.x_range = {0.0, m.duration_s()};
    h.y_range = {0.0, nyquist_hz};
    h.color_map = plot::ColorMap::magma;
    h.log_color = true;
    if (top > 0) h.color_limits = plot::Limits{top * 1e-3, top};  // three decades: noise cross-terms stay dark
    h.color_label = "W(t, f) (signal²)";
    p.heat_map = h;
    plot::Marker lti;
    lti.orientation = plot::Orientation::horizontal;
    lti.value = lti_bandwidth_hz;
    lti.label = "Ω*_LTI " + fmt(lti_bandwidth_hz, "%.0f") + " Hz";
    lti.color = plot::rgb(0x7FDBFF);
    p.markers.push_back(lti);
    for (const auto& s : segments) {
      if (std::find(s.channels.begin(), s.channels.end(), static_cast<int>(c)) == s.channels.end()) continue;
      const double pad = 0.0015;
      p.rectangles.push_back({{s.start_s - pad, s.end_s + pad}, {lti_bandwidth_hz, std::min(nyquist_hz, std::max(s.frequency_hz, lti_bandwidth_hz * 1.01))},
                              "α", plot::rgb(0xFFFFFF), plot::LineStyle::solid, 1.5});
    }
    p.y_limits = plot::Limits{0.0, nyquist_hz};
    f.panels.push_back(std::move(p));
  }
  return f;
}

plot::Figure profile_figure(const Signal& profile, double lti_bandwidth_hz, const std::vector<DetectedSegment>& segments, const std::string& title,
                            FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "time (s)";
  p.y_label = "Q bandwidth Ω (Hz)";
  p.series.push_back({"Ω(k), LTV Q", profile.times_s(), profile.samples().col(0), plot::method_color("ltv"), plot::LineStyle::solid, 1.8, false});
  plot::Series lti{"Ω*_LTI, LTI Q", profile.times_s(), Eigen::VectorXd::Constant(profile.length(), lti_bandwidth_hz), plot::method_color("lti"),
                   plot::LineStyle::dashed, 1.5, false};
  p.series.push_back(lti);
  for (const auto& s : segments) {
    plot::Marker m;
    m.value = s.time_s;
    m.color = plot::rgb(0xB0B0B0);
    m.line_width = 0.7;
    p.markers.push_back(m);
  }
  f.panels.push_back(std::move(p));
  return f;
}

}  // namespace fftune::figures
