#include "server/jobs/kinds/ilc_kinds.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/ilc/noilc.h"
#include "core/stage/virtual_stage.h"
#include "server/app/ilc_service.h"
#include "server/http/problem.h"
#include "server/jobs/ilc_job_support.h"
#include "server/jobs/ilc_params.h"
#include "server/jobs/job_support.h"
#include "server/json/enum_names.h"
#include "server/json/ilc_json.h"
#include "server/json/reference_json.h"
#include "server/json/trial_json.h"

namespace fftune::server::ilc_jobs {

JobKind ilc_run_kind(App& app) {
  return JobKind{
      "ilc_run",
      "run an ILC session on the virtual stage for a number of iterations (POST /ilc-sessions/{id}/run)",
      job_schemas("ilc_run"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "session_id", "params", 1, std::int64_t{1} << 62);
        const int n = static_cast<int>(require_integer(p, "iterations", "params", 1, 1000));
        const auto s = app.repo.get_ilc_session(id);
        if (!s) throw ApiError::unprocessable("ILC session " + std::to_string(id) + " does not exist", "params.session_id");
        if (s->stage != "sim") throw ApiError::bad_request("only sessions on the virtual stage (stage sim) can be run", "params.session_id");
        if (s->status != "waiting_for_trial") throw ApiError::conflict("ILC session " + std::to_string(id) + " is " + s->status);
        // The target iteration makes a re-queued run (after a restart) resume, not start over.
        return {{{"session_id", id}, {"iterations", n}, {"until_iteration", s->iteration + n}}, s->axis_id};
      },
      [&app](JobContext& ctx) {
        const std::int64_t id = ctx.params().at("session_id");
        const int until = ctx.params().at("until_iteration");
        LoadedSession s = load_session(app, id);
        app.repo.set_ilc_session_status(id, "running", "learning on the virtual stage (job " + std::to_string(ctx.job().id) + ")");
        VirtualStage stage(s.axis.model->simulator);
        const int start = s.learner->iteration();
        try {
          while (s.learner->status() == IlcStatus::kWaitingForTrial && s.learner->iteration() < until) {
            const int it = s.learner->iteration();
            const std::uint64_t seed = s.axis.model->simulator.seed * 1000003ull + static_cast<std::uint64_t>(id) * 10007ull + static_cast<std::uint64_t>(it);
            const Reference ref = reference_from_record(s.reference);
            const TrialSignals t = stage.run({ref.position, s.learner->feedforward(), seed});
            const TrialContext tc{s.axis.record, *s.axis.model, &s.reference, app.limits};
            storage::NewTrial trial = trial_from_simulation(t, tc, {{"stage", "sim"}, {"seed", seed}, {"job_id", ctx.job().id}});
            trial.created_by = ctx.job().stamp.created_by;
            learn_from_trial(app, s, t, std::move(trial));
            const double done = static_cast<double>(s.learner->iteration() - start) / std::max(1, until - start);
            if (!ctx.progress(done, "iteration " + std::to_string(s.learner->iteration()))) throw Cancelled();
          }
        } catch (const Cancelled&) {
          if (!ctx.stopping()) {
            app.repo.set_ilc_session_status(id, std::string(names::ilc_statuses().name(s.learner->status())), s.learner->status_reason());
          }
          throw;
        }
        // A session that is still waiting stays waiting (more runs or uploads may follow).
        app.repo.set_ilc_session_status(id, std::string(names::ilc_statuses().name(s.learner->status())), s.learner->status_reason());
        const Json history = run_history_json(s.learner->history());
        return JobOutput{{{"session_id", id}, {"status", std::string(names::ilc_statuses().name(s.learner->status()))}, {"iteration", s.learner->iteration()}, {"history", history}}, {}};
      },
      [&app](const Json& p) {
        const auto session = app.repo.get_ilc_session(p.at("session_id"));
        if (!session) throw ApiError::unprocessable("ILC session does not exist", "params.session_id");
        const JobShape shape = job_shape(app, session->axis_id, session->reference_id);
        const double iterations = p.at("iterations").get<double>();
        const JobCost c = trials_cost(shape, iterations, 3.0, "params.iterations");
        return session->algorithm == "noilc" ? c + noilc_cost(shape, iterations, "params.iterations") : c;
      }};
}

}  // namespace fftune::server::ilc_jobs
