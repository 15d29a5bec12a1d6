#pragma once
/// @file
/// What the plot endpoints share: ?width=/?height= parsing, PNG responses, and the feedforward
/// plots (ff_plots.cc) that plots_api.cc dispatches to.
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
/// The figure as PNG, or — for ?format=csv or Accept: text/csv — the data it plots
/// (plot::figure_csv): the "data" link of every report figure is its PNG URL + &format=csv.
Response figure_response(const Request& req, const plot::Figure& figure);

/// The plots of the feedforward job kinds (pipeline, ff_fit, deltaf_search, evaluate,
/// iv_tuning, mdi_ilc, compare); nullopt for another kind or an unknown name.
std::optional<Response> ff_job_plot(App& app, const Request& req, const storage::JobRecord& job);

}  // namespace fftune::server
