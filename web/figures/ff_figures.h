#pragma once
/// @file
/// The figures of the feedforward jobs and controllers:
///  - the basis fit to the ILC signal (seed 000 Fig. 7): u_ILC and the fitted Σθ d^{(i)}, residual;
///  - the ΔF fit error against d (Fig. 8a/14a): the best stable candidate's output error and the
///    smallest equation error per d;
///  - the ΔF output against the residual ILC signal it was fitted to (Fig. 8b);
///  - errors per stage or method, each in its own panel with the moving average ± moving standard
///    deviation band (Fig. 9/16, eq. 17–18);
///  - cumulative power spectra of errors (seed 001 Fig. 7, seed 003 Fig. 15b);
///  - RMS and max |e| per iteration for several methods (seed 003 Fig. 9/11);
///  - an axis's evaluated error over time, best so far;
///  - Bode of the nominal plant inverse against feedforward controllers r → u_ff (seed 000 Fig.
///    10, seed 003 Fig. 5/13).
#include <string>
#include <vector>

#include "core/lti/state_space.h"
#include "core/signal/signal.h"
#include "web/figures/ilc_figures.h"
#include "web/plot/plot.h"

namespace fftune::figures {

plot::Figure basis_fit_figure(const Signal& ilc_signal, const Signal& fitted, const std::string& input_unit, const std::string& title,
                              FigureSize size);

/// One point per d.
struct DeltaFPerD {
  int d, m, n;
  double output_error;     ///< of the best stable candidate (NaN if none)
  double equation_error;   ///< the smallest equation error at that d (any stability)
};
plot::Figure deltaf_per_d_figure(const std::vector<DeltaFPerD>& per_d, double target_rms, int best_d, const std::string& input_unit,
                                 const std::string& title, FigureSize size);

plot::Figure deltaf_fit_figure(const Signal& target, const Signal& output, const std::string& input_unit, const std::string& title,
                               FigureSize size);

/// Each curve in its own panel (errors of different stages differ by orders of magnitude), with
/// MA ± MSD over `window` samples; the panel title carries RMS and max.
plot::Figure stage_errors_figure(const std::vector<Curve>& errors, const std::string& output_unit, int window, const std::string& title,
                                 FigureSize size);

/// Cumulative power spectrum (channel 0) of each curve, log frequency axis.
plot::Figure cumulative_spectrum_figure(const std::vector<Curve>& errors, const std::string& output_unit, const std::string& title,
                                        FigureSize size);

/// RMS (top) and max |e| (bottom) per iteration, one line per method, log y; vertical markers
/// where the reference changes.
struct MethodHistory {
  std::string method;
  std::vector<double> rms, max_abs;
};
plot::Figure iterations_figure(const std::vector<MethodHistory>& methods, const std::vector<int>& reference_changes,
                               const std::string& output_unit, const std::string& title, FigureSize size);

/// An axis's controller evaluations in the order they ran: each evaluation a dot in its method's
/// colour, and the best RMS so far as a step line — does tuning keep improving this machine?
/// A non-finite RMS (a diverged run) is left out of both.
struct EvaluationPoint {
  std::string method;
  double rms;
};
plot::Figure evaluation_timeline_figure(const std::vector<EvaluationPoint>& points, const std::string& output_unit, const std::string& title,
                                        FigureSize size);

/// A frequency response to draw against the plant inverse.
struct ResponseCurve {
  std::string label;
  std::string method;
  Eigen::VectorXcd response;
};
/// |·| in dB and phase in degrees over frequencies_hz (log axis), the plant inverse 1/P (nominal,
/// SISO) in black first.
plot::Figure feedforward_bode_figure(const StateSpace& plant, const Eigen::VectorXd& frequencies_hz, const std::vector<ResponseCurve>& curves,
                                     const std::string& input_unit, const std::string& output_unit, const std::string& title, FigureSize size);

}  // namespace fftune::figures
