#include "core/lti/loop_analysis.h"

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/frequency_evaluator.h"
#include "core/lti/interconnect.h"
#include "core/lti/stability.h"

namespace fftune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double wrap_degrees(double deg) {
  double w = std::fmod(deg + 180.0, 360.0);
  if (w <= 0.0) w += 360.0;
  return w - 180.0;  // (−180, 180]
}

/// Bisection for a sign change of g on [a, b] (log-frequency), g(a) g(b) < 0.
template <typename G>
double bisect_log(const G& g, double a, double b) {
  double ga = g(a);
  for (int i = 0; i < 80 && (b - a) > 1e-10 * a; ++i) {
    const double m = std::sqrt(a * b);
    const double gm = g(m);
    if ((gm < 0) == (ga < 0)) {
      a = m;
      ga = gm;
    } else {
      b = m;
    }
  }
  return std::sqrt(a * b);
}

}  // namespace

Eigen::VectorXd log_frequency_grid(double f_min_hz, double f_max_hz, int points) {
  FFTUNE_CHECK_ARG(std::isfinite(f_min_hz) && f_min_hz > 0.0, "f_min_hz", "must be > 0");
  FFTUNE_CHECK_ARG(std::isfinite(f_max_hz) && f_max_hz > f_min_hz, "f_max_hz",
                   "must exceed f_min_hz (" + format_number(f_min_hz) + ")");
  FFTUNE_CHECK_ARG(points >= 2, "points", "must be >= 2");
  Eigen::VectorXd grid(points);
  const double l0 = std::log(f_min_hz), l1 = std::log(f_max_hz);
  for (int i = 0; i < points; ++i) grid(i) = std::exp(l0 + (l1 - l0) * i / (points - 1));
  grid(points - 1) = f_max_hz;
  return grid;
}

double SisoMargins::bandwidth_hz() const { return gain_crossovers.empty() ? kNaN : gain_crossovers.front().frequency_hz; }

const GainCrossover* SisoMargins::headline_crossover() const {
  const GainCrossover* best = nullptr;
  for (const GainCrossover& g : gain_crossovers)  // ascending in frequency
    if (!best || std::abs(g.phase_margin_deg) < std::abs(best->phase_margin_deg) - 1e-9) best = &g;
  return best;
}

double SisoMargins::crossover_hz() const {
  const GainCrossover* g = headline_crossover();
  return g ? g->frequency_hz : kNaN;
}

double SisoMargins::phase_margin_deg() const {
  const GainCrossover* g = headline_crossover();
  return g ? g->phase_margin_deg : kNaN;
}

double SisoMargins::worst_gain_margin_db() const {
  double worst = kNaN;
  for (const auto& pc : phase_crossovers) {
    if (std::isnan(worst) || std::abs(pc.gain_margin_db) < std::abs(worst)) worst = pc.gain_margin_db;
  }
  return worst;
}

SisoMargins siso_margins(const std::function<std::complex<double>(double)>& loop, double f_min_hz, double f_max_hz,
                         int points) {
  FFTUNE_CHECK_ARG(points >= 10, "points", "must be >= 10");
  const Eigen::VectorXd grid = log_frequency_grid(f_min_hz, f_max_hz, points);
  std::vector<std::complex<double>> L(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) L[static_cast<std::size_t>(i)] = loop(grid(i));
  auto log_gain = [&loop](double f) { return std::log(std::abs(loop(f))); };
  auto imag_part = [&loop](double f) { return loop(f).imag(); };
  SisoMargins margins;
  for (int i = 0; i + 1 < points; ++i) {
    const auto a = L[static_cast<std::size_t>(i)];
    const auto b = L[static_cast<std::size_t>(i + 1)];
    if ((std::abs(a) - 1.0) * (std::abs(b) - 1.0) < 0.0) {
      const double f = bisect_log(log_gain, grid(i), grid(i + 1));
      const double phase_deg = std::arg(loop(f)) * 180.0 / std::numbers::pi;
      margins.gain_crossovers.push_back({f, wrap_degrees(180.0 + phase_deg)});
    }
    if (a.imag() * b.imag() < 0.0 && (a.real() < 0.0 || b.real() < 0.0)) {
      const double f = bisect_log(imag_part, grid(i), grid(i + 1));
      const std::complex<double> value = loop(f);
      if (value.real() < 0.0) margins.phase_crossovers.push_back({f, -20.0 * std::log10(std::abs(value))});
    }
  }
  return margins;
}

LoopAnalysis analyze_loop(const StateSpace& plant, const StateSpace& controller, double f_min_hz, double f_max_hz,
                          int points) {
  const LoopSystems loops = loop_systems(plant, controller);
  const TimeBase& tb = plant.time_base();
  if (f_max_hz <= 0.0) {
    FFTUNE_CHECK_ARG(tb.is_discrete(), "f_max_hz", "must be given for a continuous-time loop");
    f_max_hz = 0.999 * tb.nyquist_hz();
  }
  if (tb.is_discrete()) {
    FFTUNE_CHECK_ARG(f_max_hz <= tb.nyquist_hz(), "f_max_hz",
                     "exceeds the Nyquist frequency " + format_number(tb.nyquist_hz()) + " Hz");
  }
  LoopAnalysis analysis{};
  const StateSpace closed = feedback(plant, controller);
  const Eigen::VectorXcd poles = closed.poles();
  analysis.closed_loop_spectral_radius = stability_measure(poles, tb);
  analysis.closed_loop_stable = roots_are_stable(poles, tb);
  const Eigen::VectorXd grid = log_frequency_grid(f_min_hz, f_max_hz, points);
  analysis.peak_sensitivity_db = -std::numeric_limits<double>::infinity();
  const FrequencyEvaluator sensitivity(loops.sensitivity);
  for (Eigen::Index i = 0; i < grid.size(); ++i) {
    const Eigen::MatrixXcd S = sensitivity.at_frequency(grid(i));
    const double sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(S).singularValues()(0);
    const double db = 20.0 * std::log10(sigma);
    if (db > analysis.peak_sensitivity_db) {
      analysis.peak_sensitivity_db = db;
      analysis.peak_sensitivity_hz = grid(i);
    }
  }
  if (plant.is_siso()) {
    const FrequencyEvaluator loop(loops.loop);
    auto L = [&](double f) { return loop.at_frequency(f)(0, 0); };
    analysis.channels.push_back(siso_margins(L, f_min_hz, f_max_hz, points));
  } else {
    for (int i = 0; i < plant.outputs(); ++i) {
      auto li = [&, i](double f) {
        const Eigen::MatrixXcd S = sensitivity.at_frequency(f);
        return 1.0 / S(i, i) - 1.0;
      };
      analysis.channels.push_back(siso_margins(li, f_min_hz, f_max_hz, points));
    }
  }
  return analysis;
}

}  // namespace fftune
