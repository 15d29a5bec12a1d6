#include "server/jobs/kinds/ff_kinds.h"

#include "core/common/format.h"
#include "core/ff/procedures.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"

namespace fftune::server::ff_jobs {

JobKind ff_fit_kind(App& app) {
  return JobKind{
      "ff_fit",
      "seed 000 eq. 13–15: least squares of an ILC signal on the planned derivatives (QR), with standard errors and conditioning",
      job_schemas("ff_fit"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        Json n = normalize_target(app, p).params;
        terms_from(p, "terms", {});
        return {n, n.at("axis_id").get<std::int64_t>()};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const Target t = load_target(app, p);
        BasisSpec spec;
        spec.terms = terms_from(p, "terms", spec.terms);
        std::vector<std::string> names;
        for (BasisTerm b : spec.terms) names.push_back(to_string(b));
        const LeastSquaresFit fit = core_call([&] {
          require_compatible(t.ar.ref.position, t.signal, "target");
          return least_squares(basis_regressor(t.ar.ref, spec, 0), t.signal.channel(0), names, "reference");
        });
        const FeedforwardController c = FeedforwardController::basis(spec, fit.coefficients, t.ar.axis.record.sample_time_s);
        const std::int64_t id = store_controller(app, ctx, c, t.ar.axis, "basis fit (job " + std::to_string(ctx.job().id) + ")", t.provenance, fit.residual_rms);
        Json result = fit_json(spec, fit, *t.ar.axis.model);
        result["controller_id"] = id;
        result["plots"] = {"basis_fit", "bode"};
        const double T = t.ar.axis.record.sample_time_s;
        return JobOutput{result, {{"ilc_signal", t.signal}, {"basis_fit", Signal(t.signal.samples() - Eigen::MatrixXd(fit.residual), T)}}};
      },
      [&app](const Json& p) {
        const JobShape shape = target_shape(app, p);
        JobCost c;
        c.bytes = 8.0 * shape.samples * 3.0 * (5.0 + 4.0);  // regressor, its QR, target, residual
        c.seconds = 4.0 * shape.samples * 25.0 / kFlopsPerSecond;
        c.field = "params.reference_id";
        c.basis = "a least-squares fit over " + format_number(shape.samples) + " samples";
        return c;
      }};
}

}  // namespace fftune::server::ff_jobs
