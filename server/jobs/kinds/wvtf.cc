#include "server/jobs/kinds/ilc_kinds.h"

#include <cmath>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/ilc/wigner_ville.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_job_support.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_support.h"
#include "server/json/ilc_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ilc_jobs {

JobKind wvtf_kind(App& app) {
  return JobKind{
      "wvtf",
      "seed 002 sec. V-B: Wigner–Ville distribution of a trial's error and its α-segments above the LTI bandwidth",
      job_schemas("wvtf"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "trial_id", "params", 1, std::int64_t{1} << 62);
        const auto t = app.repo.get_trial(id, false);
        if (!t) throw ApiError::unprocessable("trial " + std::to_string(id) + " does not exist", "params.trial_id");
        const ilc_params::WvtfParams w = ilc_params::wvtf().parse(p, "params");
        Json n = p;
        n["window"] = w.window;
        n["lti_bandwidth_hz"] = require_positive_number(p, "lti_bandwidth_hz", "params");
        if (2 * n["window"].get<std::int64_t>() + 1 > t->length) throw ApiError::bad_request("2 N_W + 1 exceeds the trial length", "params.window");
        if (n["lti_bandwidth_hz"].get<double>() >= 0.5 / t->sample_time_s) throw ApiError::bad_request("must be below the Nyquist frequency", "params.lti_bandwidth_hz");
        return {n, t->axis_id};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const auto t = app.repo.get_trial(p.at("trial_id"), true);
        if (!t) throw ApiError::not_found("trial " + std::to_string(p.at("trial_id").get<std::int64_t>()) + " was deleted");
        const Signal* e = find_signal(*t, "e");
        if (!e) throw ApiError::bad_request("the trial has no error signal", "params.trial_id");
        ilc_params::WvtfParams w = ilc_params::wvtf().parse(p, "params");
        w.detection.lti_bandwidth_hz = p.at("lti_bandwidth_hz");
        const int window = w.window;
        const auto segments = core_call([&] { return detect_alpha_segments(*e, window, w.detection); });
        JobOutput out{{{"alpha_segments", segments_json(segments)}, {"window", window}, {"rule", "see docs/algorithms.md (α-segment detection)"},
                       {"plots", {"wvtf"}}},
                      {{"error", *e}}};
        for (Eigen::Index c = 0; c < e->channels(); ++c) {
          if (!ctx.progress(static_cast<double>(c) / static_cast<double>(e->channels()), "channel " + std::to_string(c))) throw Cancelled();
          out.signals.push_back({"wvtf_" + std::to_string(c), wvtf_signal(wigner_ville(*e, window, c), e->sample_time_s(), 1500)});
        }
        out.result["frequency_bins"] = out.signals.back().signal.channels();
        return out;
      },
      [&app](const Json& p) {
        const auto t = app.repo.get_trial(p.at("trial_id"), false);
        if (!t) throw ApiError::unprocessable("trial does not exist", "params.trial_id");
        const double N = static_cast<double>(t->length);
        const double window = p.at("window").get<double>();
        const double M = std::exp2(std::ceil(std::log2(2.0 * window + 1.0)));
        JobCost c;
        // The M × N map of one channel at a time (and 10 % for its FFT rows and the allocator),
        // its decimated copy (1500 columns) and the trial's signals (measured: 0.96 of this).
        c.bytes = 1.1 * 8.0 * M * N + 8.0 * 1500.0 * M + 8.0 * N * 16.0;
        const auto axis = app.repo.get_axis(t->axis_id);
        c.seconds = 6.0 * (axis ? axis->outputs : 1) * N * M * std::log2(M) / kFlopsPerSecond;
        c.field = "params.window";
        c.basis = "a Wigner–Ville map of " + format_number(M) + " bins × " + format_number(N) + " samples";
        return c;
      }};
}

}  // namespace fftune::server::ilc_jobs
