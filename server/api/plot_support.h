#pragma once
/// @file
/// What the plot endpoints share: ?width=/?height= parsing, the moving window, PNG responses.
#include <optional>

#include "server/app/app.h"
#include "server/http/request.h"
#include "web/figures/ilc_figures.h"
#include "web/plot/plot.h"

namespace fftune::server {

/// An integer query parameter in [kMinFigureSizePx, kMaxFigureSizePx]. @throws ApiError 400.
int size_param(const Request& req, const char* name, int fallback);
/// ?width= and ?height= with defaults.
figures::FigureSize size_of(const Request& req, int width, int height);
/// The moving average / moving standard deviation window of seed 000 eq. 17–18 by default:
/// 42 ms, the paper's 210 samples at 5 kHz, whatever the axis's rate.
inline constexpr double kDefaultMovingWindowS = 0.042;
/// A request's MA/MSD window: ?window_s= (seconds), or ?window= (samples, 1 … 100000), or the
/// default kDefaultMovingWindowS.
struct MovingWindow {
  std::optional<int> samples;
  double seconds = kDefaultMovingWindowS;
  /// In samples at `sample_time_s`, at least one. @throws ApiError 400 naming window_s if it spans
  /// more than 100000 samples.
  int at(double sample_time_s) const;
};
/// @throws ApiError 400 naming the parameter (both given, or out of range).
MovingWindow moving_window(const Request& req);
/// moving_window(req).at(sample_time_s).
int moving_window_samples(const Request& req, double sample_time_s);

/// The figure as PNG, or — for ?format=csv or Accept: text/csv — the data it plots
/// (plot::figure_csv): the "data" link of every report figure is its PNG URL + &format=csv.
Response figure_response(const Request& req, const plot::Figure& figure);

}  // namespace fftune::server
