#pragma once
/// @file
/// The figures of ILC sessions and of the seed 002 jobs: convergence per iteration (Fig. 19/20),
/// first vs last iteration error (Fig. 18), the learned feedforward, the XY contour against the
/// reference with an exploded corner (Fig. 17), the bandwidth-search history (Fig. 10), the
/// Wigner–Ville map with its α-segments (Fig. 12), the bandwidth profile Ω(k) (Fig. 13/19) and
/// feedback / LTI-Q / LTV-Q errors per axis (Fig. 18, Table II).

#include <optional>
#include <string>
#include <vector>

#include "core/ilc/learner.h"
#include "core/ilc/wigner_ville.h"
#include "core/signal/signal.h"
#include "web/plot/plot.h"

namespace fftune::figures {

struct FigureSize {
  int width_px = 1000;
  int height_px = 600;
};

/// Channel names for an axis with `outputs` outputs ("X", "Y", "Z" for three; "" for one).
std::vector<std::string> output_names(int outputs);

/// RMS and max |e| per iteration (log scale), one line per channel.
plot::Figure convergence_figure(const std::vector<IlcIteration>& history, const std::string& output_unit, const std::string& title,
                                FigureSize size);

/// A labelled signal drawn in its method's colour (plot::method_color(method)).
struct Curve {
  std::string label;
  std::string method;                ///< picks the colour (plot::method_color)…
  Signal signal;
  std::optional<plot::Color> color = std::nullopt;  ///< …unless set (a second curve of one method)
  plot::Color colour() const { return color ? *color : plot::method_color(method); }
};

/// Errors of several trials (e.g. the first and the last iteration), one panel per channel.
plot::Figure compare_errors_figure(const std::vector<Curve>& errors, const std::string& output_unit, const std::string& title, FigureSize size);

/// A feedforward signal, one panel per channel.
plot::Figure feedforward_figure(const Signal& u, const std::string& input_unit, const std::string& title, FigureSize size);

/// XY contour: the reference and measured outputs (channels 0 and 1) in µm, with an exploded view
/// of the sharpest corner of the reference.
plot::Figure contour_figure(const Signal& reference, const std::vector<Curve>& outputs, const std::string& title, FigureSize size);

/// One step of a bandwidth search for plotting.
struct SearchStepView {
  double bandwidth_hz;
  bool converged;
  std::vector<double> rms;  ///< per iteration, norm over channels
};
/// Seed 002 Fig. 10: RMS error per iteration for each Q bandwidth.
plot::Figure bandwidth_search_figure(const std::vector<SearchStepView>& steps, double max_convergent_hz, const std::string& output_unit,
                                     const std::string& title, FigureSize size);

/// Seed 002 Fig. 12: the distribution (time × frequency, positive part, log colour) of each channel
/// with the α-segments outlined and Ω*_LTI marked. maps[c] is N' × M (rows time, cols frequency
/// bins 0 … Nyquist) as stored by the wvtf job.
plot::Figure wvtf_figure(const std::vector<Signal>& maps, const std::vector<DetectedSegment>& segments, double lti_bandwidth_hz,
                         double nyquist_hz, const std::string& title, FigureSize size);

/// Seed 002 Fig. 13/19: Ω(k) over time with Ω*_LTI and the α-segment times.
plot::Figure profile_figure(const Signal& profile_hz, double lti_bandwidth_hz, const std::vector<DetectedSegment>& segments,
                            const std::string& title, FigureSize size);

}  // namespace fftune::figures
