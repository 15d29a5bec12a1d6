#include "server/jobs/kinds/ilc_kinds.h"

#include <cmath>

#include "core/common/format.h"
#include "core/ilc/procedures.h"
#include "core/ilc/wigner_ville.h"
#include "core/stage/virtual_stage.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_job_support.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_support.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ilc_jobs {

JobKind ltv_q_tuning_kind(App& app) {
  return JobKind{
      "ltv_q_tuning",
      "seed 002 sec. V, Fig. 14: Ω*_LTI, WVTF α-segments, then the bandwidth profile Ω(k) tuned over learning iterations",
      job_schemas("ltv_q_tuning"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const auto [axis, ref] = axis_reference_ids(app, p);
        ilc_params::ltv_q_tuning().parse(p, "params");
        return {p, axis};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const AxisAndReference ar = load_axis_and_reference(app, p.at("axis_id"), p.at("reference_id"));
        LtvTuningSpec spec = ilc_params::ltv_q_tuning().parse(p, "params");
        spec.search.learning = spec.learning;
        VirtualStage stage = job_stage(*ar.axis.model, ctx.job().id);
        const LtvTuningResult r = core_call([&] {
          return ltv_q_tuning(*ar.axis.model, stage, ar.ref, spec, [&ctx](double f, const std::string& m) { return ctx.progress(f, m); });
        });
        Json segments = Json::array();
        for (const auto& s : r.profile.segments) segments.push_back({{"time_s", s.time_s}, {"bandwidth_hz", s.bandwidth_hz}, {"width_samples", s.width_samples}});
        Json candidates = Json::array();
        for (const auto& c : r.candidates) {
          candidates.push_back({{"beta_hz", c.beta_hz}, {"alpha_hz", c.alpha_hz}, {"width_samples", c.width}, {"converged", c.converged}, {"max_error", c.max_error}});
        }
        Json result = {{"lti_bandwidth_hz", r.lti_bandwidth_hz},
                       {"alpha_segments", segments_json(r.alpha_segments)},
                       {"profile", {{"type", "gaussian_ltv"}, {"beta_hz", r.profile.beta_hz}, {"segments", segments},
                                    {"smoothing_samples", r.profile.smoothing_samples}, {"support", spec.learning.support}}},
                       {"feedback_max", per_axis(r.feedback_max)},
                       {"lti_max", per_axis(r.lti_max)},
                       {"ltv_max", per_axis(r.ltv_max)},
                       {"candidates", candidates},
                       {"plots", {"errors", "profile", "wvtf", "contour", "bandwidth_search"}}};
        if (r.search) {
          Json steps = Json::array();
          for (const auto& s : r.search->steps) steps.push_back({{"bandwidth_hz", s.bandwidth_hz}, {"converged", s.converged}, {"history", history_json(s.history)}});
          result["search"] = {{"max_convergent_hz", r.search->max_convergent_hz}, {"steps", steps}};
        }
        JobOutput out{result, {}};
        const double T = ar.axis.record.sample_time_s;
        {
          VirtualStage fb = job_stage(*ar.axis.model, ctx.job().id + 1);
          out.signals.push_back({"feedback_error", fb.run({ar.ref.position, Signal::zeros(0, 1, T), std::nullopt}).e});
        }
        out.signals.push_back({"lti_error", r.lti_error});
        out.signals.push_back({"ltv_error", r.ltv_error});
        out.signals.push_back({"profile_hz", Signal(r.profile_hz, T)});
        out.signals.push_back({"ltv_feedforward", r.ltv_feedforward});
        out.signals.push_back({"reference", ar.ref.position});
        for (Eigen::Index c = 0; c < r.lti_error.channels(); ++c) {
          out.signals.push_back({"wvtf_" + std::to_string(c), wvtf_signal(wigner_ville(r.lti_error, spec.wigner_window, c), T, 1500)});
        }
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = job_shape(app, p.at("axis_id"), p.at("reference_id"));
        const LtvTuningSpec spec = ilc_params::ltv_q_tuning().parse(p, "params");
        const LearningSpec& learning = spec.learning;
        const double T = app.axes.get(app.repo, p.at("axis_id"), app.limits).record.sample_time_s;
        // The bandwidth search (unless Ω*_LTI is given), then the candidate profiles (β × α × widths).
        const double steps = spec.lti_bandwidth_hz ? 0.0 : std::floor(0.5 / T / spec.search.step_hz);
        const double candidates = static_cast<double>(spec.beta_fractions.size() * spec.alpha_factors.size() * spec.alpha_widths.size()) + 2.0;
        const double window = static_cast<double>(spec.wigner_window);
        const double M = std::exp2(std::ceil(std::log2(2.0 * window + 1.0)));
        JobCost map;
        map.bytes = 1.1 * 8.0 * M * shape.samples + 8.0 * 1500.0 * M;
        map.seconds = 6.0 * shape.channels * shape.samples * M * std::log2(M) / kFlopsPerSecond;
        map.field = "params.wigner_window";
        map.basis = "Wigner–Ville maps of " + format_number(M) + " bins";
        return trials_cost(shape, (steps + candidates) * learning.iterations, 4.0, "params.iterations", learning.support) + map;
      }};
}

}  // namespace fftune::server::ilc_jobs
