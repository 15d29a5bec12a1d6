#include "server/jobs/kinds/ff_kinds.h"

#include "core/common/format.h"
#include "core/ff/procedures.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/job_support.h"
#include "server/json/controller_json.h"
#include "server/json/ilc_json.h"

namespace fftune::server::ff_jobs {

JobKind deltaf_kind(App& app) {
  return JobKind{
      "deltaf_search",
      "seed 000 sec. V-B, VII: exhaustive (d, m, n) search of ΔF(z) = z^d B/A fitted to a residual ILC signal; stable candidates ranked by output error",
      job_schemas("deltaf_search"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        if (is_explicit_search(p)) {
          const ExplicitSearch e = explicit_search(p, app.limits);
          core_call([&] { validate(search_spec_from(p), e.target.length()); });
          return {p, std::nullopt};
        }
        const auto [n, reference_length] = normalize_target(app, p);
        input_kind_from(p);
        core_call([&] { validate(search_spec_from(p), reference_length); });
        if (p.contains("base_controller_id")) {
          const std::int64_t id = require_integer(p, "base_controller_id", "params", 1, kMaxId);
          const auto c = app.repo.get_controller(id);
          if (!c) throw ApiError::unprocessable("controller " + std::to_string(id) + " does not exist", "params.base_controller_id");
          if (c->kind != "basis") throw ApiError::bad_request("must be a basis controller (planned derivatives), not " + c->kind, "params.base_controller_id");
          if (c->axis_id != n.at("axis_id").get<std::int64_t>()) throw ApiError::bad_request("belongs to another axis", "params.base_controller_id");
        }
        return {n, n.at("axis_id").get<std::int64_t>()};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        if (is_explicit_search(p)) {
          const ExplicitSearch e = explicit_search(p, app.limits);
          DeltaFSearchSpec spec = search_spec_from(p, app.compute_threads);
          spec.keep_going = [&ctx] { return ctx.keep_going(); };
          const DeltaFSearchResult r = core_call([&] { return search_deltaf(e.target, e.input, input_kind_from(p), spec); });
          JobOutput out;
          out.signals.push_back({"target", e.target});
          if (r.found) out.signals.push_back({"deltaf_output", r.best_model.apply(e.input)});
          out.result = search_json(r);
          out.result["plots"] = {"deltaf_per_d", "deltaf_fit"};
          return out;
        }
        Target t = load_target(app, p);
        // On a base controller ΔF fits what the base leaves: the learned signal of a session that
        // ran on top of that very controller is that already; any other signal has the base's
        // feedforward for the reference subtracted (it was fitted whole before: a controller
        // 3.6 × worse than the base alone).
        std::string fitted = "the learned signal";
        if (p.contains("base_controller_id")) {
          const std::int64_t base_id = p.at("base_controller_id");
          const auto base = app.repo.get_controller(base_id);
          if (!base) throw ApiError::not_found("controller " + std::to_string(base_id) + " was deleted");
          std::optional<std::int64_t> session_base;
          if (p.contains("ilc_session_id")) {
            if (const auto session = app.repo.get_ilc_session(p.at("ilc_session_id"))) {
              const Json settings = Json::parse(session->settings_json);
              if (settings.contains("base_controller_id")) session_base = settings.at("base_controller_id").get<std::int64_t>();
            }
          }
          if (session_base == base_id) {
            fitted = "the learned signal of ILC session " + std::to_string(p.at("ilc_session_id").get<std::int64_t>()) +
                     ", which ran on top of controller " + std::to_string(base_id) + ": the residual it leaves";
          } else {
            const Signal u_base = core_call([&] { return load_controller(app, *base).feedforward(t.ar.ref); });
            t.signal = Signal(t.signal.samples() - u_base.samples(), t.signal.sample_time_s());
            fitted = "the learned signal minus controller " + std::to_string(base_id) + "'s feedforward: the residual it leaves";
          }
        }
        const DeltaFInput kind = input_kind_from(p);
        DeltaFSearchSpec spec = search_spec_from(p, app.compute_threads);
        spec.keep_going = [&ctx] { return ctx.keep_going(); };
        const DeltaFSearchResult r = core_call([&] { return search_deltaf(t.signal, t.ar.ref.derivative(kind == DeltaFInput::kSnap ? 4 : 2), kind, spec); });
        if (!ctx.progress(0.9, "search done")) throw Cancelled();
        Json result = search_json(r);
        result["fitted"] = fitted;
        JobOutput out;
        out.signals.push_back({"target", t.signal});
        if (r.found) out.signals.push_back({"deltaf_output", r.best_model.apply(t.ar.ref.derivative(kind == DeltaFInput::kSnap ? 4 : 2))});
        if (p.contains("base_controller_id") && r.found) {
          const auto base = app.repo.get_controller(p.at("base_controller_id"));
          if (!base) throw ApiError::not_found("controller " + std::to_string(p.at("base_controller_id").get<std::int64_t>()) + " was deleted");
          const FeedforwardController b = controller_from_record(*base, std::nullopt);
          const FeedforwardController c = FeedforwardController::basis_deltaf(b.basis_spec(), b.coefficients(), r.best_model);
          Json prov = t.provenance;
          prov["base_controller_id"] = base->id;
          result["controller_id"] = store_controller(app, ctx, c, t.ar.axis, "basis + ΔF (job " + std::to_string(ctx.job().id) + ")", prov,
                                                     r.best.output_error_rms);
        }
        result["plots"] = {"deltaf_per_d", "deltaf_fit"};
        if (result.contains("controller_id")) result["plots"].push_back("bode");
        out.result = result;
        return out;
      },
      [&app](const Json& p) {
        const JobShape shape = target_shape(app, p);
        JobCost data;
        // Explicit arrays arrive in the params: their text and DOM as the worker reads them and
        // their copies as signals (measured 380 B a sample); otherwise the target, the
        // reference's derivatives and the best output.
        data.bytes = 8.0 * shape.samples * (p.contains("input") ? 64.0 : 16.0);
        data.field = p.contains("input") ? "params.target" : "params.reference_id";
        data.basis = "the target and input of " + format_number(shape.samples) + " samples";
        return deltaf_cost(p, shape.samples, app.compute_threads) + data;
      }};
}

}  // namespace fftune::server::ff_jobs
