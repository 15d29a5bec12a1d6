#include "web/figures/bode_figure.h"

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/loop_analysis.h"
#include "core/lti/stability.h"
#include "core/lti/transmission_zeros.h"

namespace fftune::figures {

Eigen::VectorXd unwrapped_phase_deg(const Eigen::VectorXcd& h) {
  Eigen::VectorXd p(h.size());
  double offset = 0.0;
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    double deg = std::arg(h(i)) * 180.0 / std::numbers::pi;
    if (i > 0) {
      double candidate = deg + offset;
      while (candidate - p(i - 1) > 180.0) candidate -= 360.0, offset -= 360.0;
      while (candidate - p(i - 1) < -180.0) candidate += 360.0, offset += 360.0;
      deg = candidate;
    }
    p(i) = deg;
  }
  return p;
}

double low_frequency_phase_deg(const StateSpace& sys) {
  return -90.0 * (roots_at_z_one(sys.poles()) - roots_at_z_one(transmission_zeros(sys)));
}

Eigen::VectorXd anchored_phase_deg(const Eigen::VectorXcd& h, double anchor_deg) {
  Eigen::VectorXd p = unwrapped_phase_deg(h);
  if (p.size() == 0) return p;
  const double shift = 360.0 * std::round((anchor_deg - p(0)) / 360.0);
  return p.array() + shift;
}

namespace {

/// The unwrapped phase of a SISO system on the grid f, on the branch its integrators give. A
/// structural delay z^{-k} of a discrete system (factor_delay) is added exactly, −360° f k T,
/// after the rest's phase is unwrapped: unwrapping the delayed response itself aliases where the
/// grid's step passes half a period of the delay's phase, 1/(2 k T) Hz (for 190 samples at 5 kHz
/// the 1 200-point log grid's step does above ≈ 1.4 kHz, and the phase bent back there).
Eigen::VectorXd phase_deg(const StateSpace& sys, const Eigen::VectorXd& f) {
  if (!sys.time_base().is_discrete()) return anchored_phase_deg(sys.frequency_response_siso(f), low_frequency_phase_deg(sys));
  const DelayFactor d = factor_delay(sys);
  const Eigen::VectorXd rest = anchored_phase_deg(d.rest.frequency_response_siso(f), low_frequency_phase_deg(d.rest));
  return rest.array() - 360.0 * d.samples * sys.time_base().sample_time_s() * f.array();
}

plot::Series curve(const std::string& label, const std::string& method, const Eigen::VectorXd& f, const Eigen::VectorXd& y) {
  plot::Series s;
  s.label = label;
  s.x = f;
  s.y = y;
  s.color = plot::method_color(method);
  s.line_width = method == "loop" ? 2.0 : 1.5;
  if (method == "sensitivity" || method == "complementary") s.style = plot::LineStyle::dashed;
  return s;
}

plot::Marker horizontal(double value) {
  plot::Marker m;
  m.orientation = plot::Orientation::horizontal;
  m.value = value;
  m.style = plot::LineStyle::solid;
  m.color = plot::rgb(0x808080);
  m.line_width = 0.8;
  return m;
}

}  // namespace

plot::Figure bode_figure(const AxisModel& axis, const std::vector<double>& crossovers_hz, const BodeFigureOptions& o) {
  const LoopSystems loops = loop_systems(axis.plant, axis.feedback);
  const double nyquist = axis.plant.time_base().nyquist_hz();
  const Eigen::VectorXd f = log_frequency_grid(std::max(0.1, nyquist * 1e-4), 0.999 * nyquist, o.points);
  const bool siso = axis.plant.is_siso();
  auto magnitude_db = [&](const StateSpace& sys) {
    const auto responses = sys.frequency_response(f);
    Eigen::VectorXd db(f.size());
    for (Eigen::Index i = 0; i < f.size(); ++i) {
      const Eigen::MatrixXcd& H = responses[static_cast<std::size_t>(i)];
      db(i) = 20.0 * std::log10(siso ? std::abs(H(0, 0)) : Eigen::JacobiSVD<Eigen::MatrixXcd>(H).singularValues()(0));
    }
    return db;
  };
  const std::string in = axis.input_unit.empty() ? "u" : axis.input_unit;
  const std::string sv = siso ? "" : "σ̄ ";
  plot::Figure fig;
  fig.width_px = o.width_px;
  fig.height_px = o.height_px;
  fig.title = o.title;
  fig.share_x = true;
  plot::Panel models;  // the two models, in their own units
  models.x_scale = plot::Scale::log10;
  models.x_label = "frequency (Hz)";
  models.y_label = sv + "magnitude (dB)";
  models.series.push_back(curve(sv + "P (dB re 1 " + axis.output_unit + "/" + in + ")", "plant", f, magnitude_db(axis.plant)));
  models.series.push_back(curve(sv + "K (dB re 1 " + in + "/" + axis.output_unit + ")", "controller", f, magnitude_db(axis.feedback)));
  plot::Panel loop = models;  // the loop functions, dimensionless
  loop.series.clear();
  loop.y_label = sv + "magnitude (dB)";
  loop.series.push_back(curve(sv + "L = P K", "loop", f, magnitude_db(loops.loop)));
  loop.series.push_back(curve(sv + "S", "sensitivity", f, magnitude_db(loops.sensitivity)));
  loop.series.push_back(curve(sv + "T", "complementary", f, magnitude_db(loops.complementary)));
  loop.markers.push_back(horizontal(0.0));
  for (double fc : crossovers_hz) {
    if (!std::isfinite(fc)) continue;
    plot::Marker m;
    m.value = fc;
    char label[64];
    std::snprintf(label, sizeof label, "crossover %.4g Hz", fc);
    m.label = label;
    loop.markers.push_back(m);
    m.label.clear();
    models.markers.push_back(m);
  }
  fig.panels.push_back(std::move(models));
  if (!siso) {
    fig.panels.push_back(std::move(loop));
    return fig;
  }
  plot::Panel phase = fig.panels.front();
  phase.series.clear();
  phase.markers.clear();
  phase.y_label = "phase (°)";
  // ∠L = ∠P + ∠K exactly for SISO (each unwrapped, so their sum is too); L's own realization
  // would hide P's delay among K's states, where factor_delay does not find it.
  const Eigen::VectorXd plant_phase = phase_deg(axis.plant, f), controller_phase = phase_deg(axis.feedback, f);
  phase.series.push_back(curve("∠P", "plant", f, plant_phase));
  phase.series.push_back(curve("∠K", "controller", f, controller_phase));
  phase.series.push_back(curve("∠L", "loop", f, plant_phase + controller_phase));
  plot::Marker m180 = horizontal(-180.0);
  m180.label = "−180°";
  phase.markers.push_back(m180);
  for (const auto& m : fig.panels.front().markers) phase.markers.push_back(m);
  fig.panels.push_back(std::move(loop));
  fig.panels.push_back(std::move(phase));
  fig.height_ratios = {1.0, 1.2, 1.0};
  return fig;
}

}  // namespace fftune::figures
