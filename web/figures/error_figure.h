#pragma once
/// @file
/// The tracking-error figure of a trial: e(t) per channel with its moving average ± moving
/// standard deviation (seed 000 eq. 17–18) as a band, in a display unit chosen from the data.

#include <string>

#include "core/signal/signal.h"
#include "web/plot/plot.h"

namespace fftune::figures {

struct ErrorFigureOptions {
  int width_px = 1000;
  int height_px = 600;
  int moving_window = 210;          ///< samples (seed 000 uses N = 210 at 5 kHz: 42 ms; the API passes 42 ms at the axis's rate)
  std::string title;
  std::string output_unit = "m";    ///< SI unit of the error
  std::vector<std::string> channel_names;  ///< e.g. {"X", "Y", "Z"}; default "channel i"
};

/// One panel per channel, stacked with a shared time axis.
plot::Figure error_figure(const Signal& e, const ErrorFigureOptions& options);

}  // namespace fftune::figures
