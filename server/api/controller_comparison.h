#pragma once
/// @file
/// Several controllers of one axis side by side on the same references (issue 7's compare page):
/// each controller's error on each reference with RMS, max |e| and the seed 000 MA/MSD metrics
/// (eq. 17–18: the largest |moving average| and the largest moving standard deviation over a
/// window), the best per metric marked. Shared by GET /api/v1/compare (JSON/CSV), its error plot
/// and /reports/compare.
///
/// Sources: "sim" (default) runs every controller on the axis's virtual stage now, with the same
/// noise realization for every controller on a reference (a fair comparison; nothing is
/// stored); "stored" uses the trial of each controller's newest stored evaluation on that
/// reference (lab or virtual), and leaves the cell empty where there is none.
#include <optional>
#include <string>
#include <vector>

#include "server/api/plot_support.h"
#include "server/app/app.h"
#include "server/http/request.h"

namespace fftune::server {

struct ComparisonRequest {
  std::vector<std::int64_t> controller_ids;  ///< 1 … 8, distinct, one axis
  std::vector<std::int64_t> reference_ids;   ///< 1 … 4, distinct
  std::string source = "sim";                ///< "sim" | "stored"
  MovingWindow moving;                       ///< ?window_s= or ?window= (server/api/plot_support.h)
  int window = 0;                            ///< the MA/MSD window in samples at the axis's rate (set by compare_controllers)
};

/// Parses ?controllers=1,2&references=3[&source=][&window=] (the API and the page share it).
/// `reference_param` is "references" (lists) or "reference" (one, for a plot).
/// @throws ApiError 400 naming the parameter.
ComparisonRequest comparison_request(const Request& req, const std::string& reference_param = "references");

struct ComparisonCell {
  std::int64_t controller_id = 0;
  std::string label;                  ///< "#3 MDI-ILC (job 2)": id and name (the kind if unnamed)
  std::string kind;
  std::optional<Signal> error;        ///< none: not evaluated on this reference (source "stored")
  std::optional<std::int64_t> trial_id;
  double rms = 0, max_abs = 0, ma = 0, msd = 0;  ///< channel 0, output unit
};

struct ComparisonReference {
  std::int64_t reference_id = 0;
  std::string name;
  std::vector<ComparisonCell> cells;  ///< in the order of controller_ids
  /// Index into cells of the smallest value of each metric (nullopt if no cell has one).
  std::optional<std::size_t> best_rms, best_max, best_ma, best_msd;
};

struct Comparison {
  AxisView axis;
  ComparisonRequest request;
  std::vector<ComparisonReference> references;
};

/// @throws ApiError 400 naming "controllers" or "references": a controller or reference that does
///         not exist, controllers on different axes, a reference of another sample time, a
///         reference the controller cannot produce feedforward for (the reason from core).
Comparison compare_controllers(App& app, const ComparisonRequest& request);

/// The comparison as CSV: reference_id, reference, controller_id, kind, label, source, trial_id,
/// rms, max_abs, ma, msd, best (the metrics the row is best in).
std::string comparison_csv(const Comparison& c);

}  // namespace fftune::server
