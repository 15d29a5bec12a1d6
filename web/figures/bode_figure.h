#pragma once
/// @file
/// The Bode figure of an axis on a shared log frequency axis up to the Nyquist frequency:
///  1. |P| and |K| in dB (each in its own unit, so they get their own panel);
///  2. |L|, |S|, |T| in dB with the 0 dB line and the gain crossover(s) marked;
///  3. the phases of P, K and L in degrees with the −180° line, each unwrapped and put on the
///     branch that its integrators give at low frequency (−90° per pole at z = 1).
/// MIMO axes get the maximum singular value σ̄ of each and no phase panel.

#include <vector>

#include "core/presets/presets.h"
#include "web/plot/plot.h"

namespace fftune::figures {

struct BodeFigureOptions {
  int width_px = 1000;
  int height_px = 900;
  int points = 1200;
  std::string title;
};

/// @param crossovers_hz gain-crossover frequencies to mark (e.g. from analyze_loop).
plot::Figure bode_figure(const AxisModel& axis, const std::vector<double>& crossovers_hz, const BodeFigureOptions& options);

/// Phase in degrees, unwrapped along the frequency grid, starting in (−360°, 0°] or (−180°, 180°]
/// (whichever keeps the first value closest to zero).
Eigen::VectorXd unwrapped_phase_deg(const Eigen::VectorXcd& response);

/// −90° per pole at z = 1 (integrator) and +90° per zero there: the phase a SISO system tends to
/// at low frequency, used to pick the 360° branch of its unwrapped phase.
double low_frequency_phase_deg(const StateSpace& sys);

/// unwrapped_phase_deg shifted by the multiple of 360° that puts its first value nearest anchor_deg.
Eigen::VectorXd anchored_phase_deg(const Eigen::VectorXcd& response, double anchor_deg);

}  // namespace fftune::figures
