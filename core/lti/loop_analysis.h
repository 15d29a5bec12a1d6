#pragma once
/// @file
/// Feedback-loop analysis on a frequency grid: gain and phase crossovers with their margins,
/// the peak of the sensitivity, closed-loop stability — SISO, and for MIMO loops the
/// loop-at-a-time margins of each channel.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <vector>

#include "core/lti/state_space.h"

namespace fftune {

/// |L| = 1 at frequency_hz; phase margin 180° + ∠L (principal value, in (−180°, 180°]).
struct GainCrossover {
  double frequency_hz;
  double phase_margin_deg;
};
/// ∠L = ±180° (L real and negative) at frequency_hz; gain margin −20 log10 |L| (dB): positive
/// where the gain may rise by that much, negative where it may fall by that much (conditionally
/// stable loops).
struct PhaseCrossover {
  double frequency_hz;
  double gain_margin_db;
};

/// Every crossover of a SISO loop between f_min and f_max, in ascending frequency.
struct SisoMargins {
  std::vector<GainCrossover> gain_crossovers;
  std::vector<PhaseCrossover> phase_crossovers;
  /// The lowest gain crossover ("control bandwidth", seed 000 sec. IV); NaN if none.
  double bandwidth_hz() const;
  /// The headline crossover, as MATLAB's margin() reports "the smallest margin": the gain
  /// crossover with the smallest |phase margin| — at a crossover L is on the unit circle and
  /// |PM| (PM in (−180°, 180°]) is its angular distance to −1, as |GM| is for the gain margins
  /// (worst_gain_margin_db) — the lower one on a tie within 1e-9°; null if none. Not simply the
  /// lowest crossover: a PID's integrator region can dip through 0 dB far below the crossover
  /// that decides the loop's robustness. A phase-stabilized resonance that lifts |L| above 1
  /// (dai-double-mass at 601 Hz, PM −91°) is 91° from −1 and not the headline when the
  /// bandwidth crossover has 44.5°.
  const GainCrossover* headline_crossover() const;
  /// headline_crossover()'s frequency; NaN if none.
  double crossover_hz() const;
  /// headline_crossover()'s phase margin, with its sign; NaN if none.
  double phase_margin_deg() const;
  /// The smallest |gain margin| over all phase crossovers, with its sign; NaN if none.
  double worst_gain_margin_db() const;
};

/// Finds every crossing on a log grid of `points` frequencies and refines each by bisection on
/// the loop function itself (to 1e-10 relative in frequency).
/// @param loop L(f) for f in Hz.
/// @throws InvalidArgument("f_min_hz"|"f_max_hz"|"points") unless 0 < f_min < f_max, points ≥ 10.
SisoMargins siso_margins(const std::function<std::complex<double>(double)>& loop, double f_min_hz, double f_max_hz,
                         int points = 20000);

/// A closed loop of plant G and controller K (negative feedback, e = r − y).
struct LoopAnalysis {
  bool closed_loop_stable;
  double closed_loop_spectral_radius;  ///< max |λ| (discrete) or max Re λ (continuous)
  double peak_sensitivity_db;          ///< max over the grid of σ̄(S(e^{jω})) in dB
  double peak_sensitivity_hz;
  /// SISO: margins of L = G K. MIMO: per output channel i, the loop-at-a-time margins of
  /// l_i = 1/S_ii − 1 (loop i broken at output i, all other loops closed).
  std::vector<SisoMargins> channels;
};

/// @param f_max_hz upper end of the grid; for discrete loops at most the Nyquist frequency
///        (default: 0.999 × Nyquist).
/// @throws InvalidArgument on dimension mismatch or an ill-posed loop.
LoopAnalysis analyze_loop(const StateSpace& plant, const StateSpace& controller, double f_min_hz = 0.1,
                          double f_max_hz = 0.0, int points = 20000);

/// Log-spaced frequency grid from f_min to f_max (Hz), inclusive.
Eigen::VectorXd log_frequency_grid(double f_min_hz, double f_max_hz, int points);

}  // namespace fftune
