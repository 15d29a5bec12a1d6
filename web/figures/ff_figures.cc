#include "web/figures/ff_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/metrics/metrics.h"
#include "web/figures/bode_figure.h"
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

Eigen::VectorXd time_axis(const Signal& s) {
  return Eigen::VectorXd::LinSpaced(s.length(), 0.0, static_cast<double>(std::max<Eigen::Index>(s.length() - 1, 0)) * s.sample_time_s());
}

double peak_of(const Signal& s) { return s.length() ? s.samples().cwiseAbs().maxCoeff() : 0.0; }

std::string fmt(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

}  // namespace

plot::Figure basis_fit_figure(const Signal& ilc_signal, const Signal& fitted, const std::string& input_unit, const std::string& title,
                              FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  f.height_ratios = {2.0, 1.0};
  const Eigen::VectorXd t = time_axis(ilc_signal);
  const Eigen::VectorXd residual = ilc_signal.channel(0) - fitted.channel(0);
  plot::Panel top;
  top.y_label = "feedforward (" + input_unit + ")";
  top.series.push_back({"ILC signal u_ILC", t, ilc_signal.channel(0), plot::method_color("ilc"), plot::LineStyle::solid, 2.0, false});
  top.series.push_back({"fitted acc/jerk/snap", t, fitted.channel(0), plot::method_color("basis"), plot::LineStyle::dashed, 1.6, false});
  plot::Panel bottom;
  bottom.x_label = "time (s)";
  bottom.y_label = "residual (" + input_unit + ")";
  bottom.series.push_back({"u_ILC − fit (target of ΔF)", t, residual, plot::method_color("deltaf"), plot::LineStyle::solid, 1.4, false});
  f.panels = {std::move(top), std::move(bottom)};
  return f;
}

plot::Figure deltaf_per_d_figure(const std::vector<DeltaFPerD>& per_d, double target_rms, int best_d, const std::string& input_unit,
                                 const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "preview d (samples)";
  p.y_label = "RMS error (" + input_unit + ")";
  p.y_scale = plot::Scale::log10;
  const Eigen::Index n = static_cast<Eigen::Index>(per_d.size());
  Eigen::VectorXd d(n), out(n), eq(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = per_d[static_cast<std::size_t>(i)];
    d(i) = r.d;
    out(i) = r.output_error;
    eq(i) = r.equation_error;
  }
  p.series.push_back({"output error, best stable (m, n)", d, out, plot::method_color("deltaf"), plot::LineStyle::solid, 2.0, true});
  p.series.push_back({"smallest equation error (any stability)", d, eq, plot::rgb(0x7F7F7F), plot::LineStyle::dashed, 1.4, true});
  p.markers.push_back({plot::Orientation::horizontal, target_rms, "residual ILC signal RMS " + fmt(target_rms), plot::rgb(0x404040),
                       plot::LineStyle::dotted, 1.0});
  p.markers.push_back({plot::Orientation::vertical, static_cast<double>(best_d), "selected d = " + std::to_string(best_d),
                       plot::method_color("deltaf"), plot::LineStyle::dashed, 1.0});
  f.panels.push_back(std::move(p));
  return f;
}

plot::Figure deltaf_fit_figure(const Signal& target, const Signal& output, const std::string& input_unit, const std::string& title,
                               FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  f.height_ratios = {2.0, 1.0};
  const Eigen::VectorXd t = time_axis(target);
  plot::Panel top;
  top.y_label = "feedforward (" + input_unit + ")";
  top.series.push_back({"residual ILC signal", t, target.channel(0), plot::method_color("ilc"), plot::LineStyle::solid, 2.0, false});
  top.series.push_back({"ΔF output", t, output.channel(0), plot::method_color("deltaf"), plot::LineStyle::dashed, 1.6, false});
  plot::Panel bottom;
  bottom.x_label = "time (s)";
  bottom.y_label = "difference (" + input_unit + ")";
  bottom.series.push_back({"residual − ΔF output", t, target.channel(0) - output.channel(0), plot::rgb(0x404040), plot::LineStyle::solid, 1.2, false});
  f.panels = {std::move(top), std::move(bottom)};
  return f;
}

plot::Figure stage_errors_figure(const std::vector<Curve>& errors, const std::string& output_unit, int window, const std::string& title,
                                 FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const Curve& c = errors[i];
    const DisplayUnit du = display_unit(peak_of(c.signal), output_unit);
    const ErrorMetrics m = error_metrics(c.signal);
    plot::Panel p;
    p.title = c.label + ": RMS " + format_with_unit(m.rms(0), du) + ", max " + format_with_unit(m.max_abs(0), du);
    p.y_label = "error (" + du.unit + ")";
    if (i + 1 == errors.size()) p.x_label = "time (s)";
    const Eigen::VectorXd t = time_axis(c.signal);
    const int w = std::max(1, std::min<int>(window, static_cast<int>(c.signal.length())));
    const Eigen::VectorXd ma = moving_average(c.signal, w).channel(0) * du.scale;
    const Eigen::VectorXd sd = moving_std(c.signal, w).channel(0) * du.scale;
    p.bands.push_back({"MA ± MSD (" + std::to_string(w) + " samples)", t, ma - sd, ma + sd, c.colour(), 0.25});
    p.series.push_back({"", t, c.signal.channel(0) * du.scale, c.colour(), plot::LineStyle::solid, 1.2, false});
    f.panels.push_back(std::move(p));
  }
  return f;
}

plot::Figure cumulative_spectrum_figure(const std::vector<Curve>& errors, const std::string& output_unit, const std::string& title,
                                        FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "frequency (Hz)";
  p.x_scale = plot::Scale::log10;
  p.y_scale = plot::Scale::log10;
  double peak = 0.0;
  for (const auto& c : errors) peak = std::max(peak, peak_of(c.signal));
  const DisplayUnit du = display_unit(peak, output_unit);
  p.y_label = "cumulative power (" + du.unit + "²)";
  for (const auto& c : errors) {
    const CumulativeSpectrum s = cumulative_power_spectrum(c.signal);
    // Skip the DC bin on the log axis.
    const Eigen::Index n = s.frequencies_hz.size() - 1;
    p.series.push_back({c.label, s.frequencies_hz.tail(n), s.cumulative.col(0).tail(n) * du.scale * du.scale, c.colour(),
                        plot::LineStyle::solid, 1.8, false});
  }
  p.legend = plot::LegendPlacement::automatic;
  f.panels.push_back(std::move(p));
  return f;
}

plot::Figure iterations_figure(const std::vector<MethodHistory>& methods, const std::vector<int>& reference_changes,
                               const std::string& output_unit, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  double peak = 0.0;
  for (const auto& m : methods)
    for (double v : m.max_abs)
      if (std::isfinite(v)) peak = std::max(peak, v);
  const DisplayUnit du = display_unit(peak, output_unit);
  for (int which = 0; which < 2; ++which) {
    plot::Panel p;
    p.y_scale = plot::Scale::log10;
    p.y_label = std::string(which == 0 ? "RMS error" : "max |e|") + " (" + du.unit + ")";
    if (which == 1) p.x_label = "iteration";
    p.x_ticks = plot::TickRule::integer;
    for (const auto& m : methods) {
      const std::vector<double>& v = which == 0 ? m.rms : m.max_abs;
      const Eigen::Index n = static_cast<Eigen::Index>(v.size());
      Eigen::VectorXd it = Eigen::VectorXd::LinSpaced(n, 1.0, static_cast<double>(n));
      Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(v.data(), n) * du.scale;
      p.series.push_back({which == 0 ? m.method : "", it, y, plot::method_color(m.method), plot::LineStyle::solid, 1.8, true});
    }
    for (int c : reference_changes)
      p.markers.push_back({plot::Orientation::vertical, c + 0.5, which == 0 ? "reference changes" : "", plot::rgb(0x808080),
                           plot::LineStyle::dotted, 1.0});
    p.legend = plot::LegendPlacement::automatic;
    f.panels.push_back(std::move(p));
  }
  return f;
}

plot::Figure evaluation_timeline_figure(const std::vector<EvaluationPoint>& points, const std::string& output_unit, const std::string& title,
                                        FigureSize size) {
  plot::Figure f = base(title, size);
  plot::Panel p;
  p.x_label = "evaluation (in the order they ran)";
  p.x_ticks = plot::TickRule::integer;
  p.y_scale = plot::Scale::log10;
  double peak = 0.0;
  for (const auto& e : points)
    if (std::isfinite(e.rms)) peak = std::max(peak, e.rms);
  const DisplayUnit du = display_unit(peak, output_unit);
  p.y_label = "RMS error (" + du.unit + ")";
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, 1.0, static_cast<double>(n));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The best so far, drawn as steps: (k, best_{k-1}) → (k, best_k).
  Eigen::VectorXd sx(2 * n), sy(2 * n);
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double v = points[static_cast<std::size_t>(k)].rms;
    sx(2 * k) = sx(2 * k + 1) = x(k);
    sy(2 * k) = std::isfinite(best) ? best * du.scale : nan;
    if (std::isfinite(v)) best = std::min(best, v);
    sy(2 * k + 1) = std::isfinite(best) ? best * du.scale : nan;
  }
  p.series.push_back({"best so far", sx, sy, plot::rgb(0x404040), plot::LineStyle::solid, 1.6, false});
  std::vector<std::string> methods;
  for (const auto& e : points)
    if (std::find(methods.begin(), methods.end(), e.method) == methods.end()) methods.push_back(e.method);
  for (const auto& m : methods) {
    // One dot per evaluation: a gap after every sample, so no line joins the dots.
    Eigen::VectorXd dx(2 * n), dy = Eigen::VectorXd::Constant(2 * n, nan);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& e = points[static_cast<std::size_t>(k)];
      dx(2 * k) = dx(2 * k + 1) = x(k);
      if (e.method == m && std::isfinite(e.rms)) dy(2 * k) = e.rms * du.scale;
    }
    p.series.push_back({m, dx, dy, plot::method_color(m), plot::LineStyle::solid, 1.5, true});
  }
  p.legend = plot::LegendPlacement::automatic;
  f.panels.push_back(std::move(p));
  return f;
}

plot::Figure feedforward_bode_figure(const StateSpace& plant, const Eigen::VectorXd& frequencies_hz, const std::vector<ResponseCurve>& curves,
                                     const std::string& input_unit, const std::string& output_unit, const std::string& title, FigureSize size) {
  plot::Figure f = base(title, size);
  f.share_x = true;
  plot::Panel mag, ph;
  mag.x_scale = ph.x_scale = plot::Scale::log10;
  mag.y_label = "magnitude (dB, " + input_unit + "/" + output_unit + ")";
  ph.y_label = "phase (°)";
  ph.x_label = "frequency (Hz)";
  std::vector<ResponseCurve> all;
  all.push_back({"nominal plant inverse 1/P", "reference", plant.frequency_response_siso(frequencies_hz).cwiseInverse()});
  // Every curve on the branch of 1/P at low frequency: +90° per integrator of P (+180° for a mass).
  const double anchor = -low_frequency_phase_deg(plant);
  all.insert(all.end(), curves.begin(), curves.end());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const ResponseCurve& c = all[i];
    const Eigen::VectorXd db = c.response.cwiseAbs().array().log10() * 20.0;
    const plot::LineStyle style = i == 0 ? plot::LineStyle::solid : plot::LineStyle::dashed;
    mag.series.push_back({c.label, frequencies_hz, db, plot::method_color(c.method), style, i == 0 ? 2.4 : 1.6, false});
    ph.series.push_back({"", frequencies_hz, anchored_phase_deg(c.response, anchor), plot::method_color(c.method), style, i == 0 ? 2.4 : 1.6, false});
  }
  mag.legend = plot::LegendPlacement::automatic;
  f.panels = {std::move(mag), std::move(ph)};
  return f;
}

}  // namespace fftune::figures
