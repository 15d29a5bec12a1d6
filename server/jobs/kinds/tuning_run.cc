#include "server/jobs/kinds/ff_kinds.h"

#include "core/ff/procedures.h"
#include "server/app/tuning_service.h"
#include "server/jobs/ff_job_support.h"
#include "server/jobs/job_support.h"
#include "server/json/trial_json.h"

namespace fftune::server::ff_jobs {

JobKind tuning_run_kind(App& app) {
  return JobKind{
      "tuning_run",
      "run a tuning session's tasks on the virtual stage (POST /tuning-sessions/{id}/run)",
      job_schemas("tuning_run"),
      [&app](const Json& p) -> std::pair<Json, std::optional<std::int64_t>> {
        const std::int64_t id = require_integer(p, "session_id", "params", 1, kMaxId);
        const auto s = app.repo.get_tuning_session(id);
        if (!s) throw ApiError::unprocessable("tuning session " + std::to_string(id) + " does not exist", "params.session_id");
        if (s->stage != "sim") throw ApiError::bad_request("only sessions on the virtual stage (stage sim) can be run", "params.session_id");
        if (s->status != "waiting_for_trial") throw ApiError::conflict("tuning session " + std::to_string(id) + " is " + s->status);
        Json n = {{"session_id", id}, {"schedule", normalize_schedule(p, 5)}, {"start_iteration", s->iteration}};
        load_schedule(app, s->axis_id, n["schedule"]);
        return {n, s->axis_id};
      },
      [&app](JobContext& ctx) {
        const Json& p = ctx.params();
        const std::int64_t id = p.at("session_id");
        LoadedTuning s = load_tuning(app, id);
        const LoadedSchedule schedule = load_schedule(app, s.record.axis_id, p.at("schedule"));
        // A re-queued run (after a restart) skips the tasks already stored.
        const int done = s.record.iteration - p.at("start_iteration").get<int>();
        app.repo.set_tuning_session_status(id, "running", "tasks on the virtual stage (job " + std::to_string(ctx.job().id) + ")");
        s.record.status = "running";
        VirtualStage stage = job_stage(*s.axis.model, ctx.job().id);
        int task = 0, total = 0;
        for (int it : schedule.iterations) total += it;
        std::string outcome = "completed";
        try {
          for (std::size_t e = 0; e < schedule.references.size() && s.record.status == "running"; ++e) {
            const AxisAndReference& ar = schedule.references[e];
            for (int i = 0; i < schedule.iterations[e] && s.record.status == "running"; ++i, ++task) {
              if (task < done) continue;
              Signal u = Signal::zeros(0, 1, 1.0);
              try {
                u = tuning_feedforward(app, s, ar.reference, "params.schedule", OverLimit::kMarkDiverged);
              } catch (const ApiError& err) {
                if (err.status() != 409) throw;
                outcome = err.what();
                s.record.status = "diverged";
                break;
              }
              const std::uint64_t seed = s.axis.model->simulator.seed * 1000003ull + static_cast<std::uint64_t>(id) * 10007ull +
                                         static_cast<std::uint64_t>(s.record.iteration);
              const TrialSignals t = stage.run({ar.ref.position, u, seed});
              const TrialContext tc{ar.axis.record, *ar.axis.model, &ar.reference, app.limits};
              storage::NewTrial trial = trial_from_simulation(t, tc, {{"stage", "sim"}, {"seed", seed}, {"job_id", ctx.job().id}});
              trial.created_by = ctx.job().stamp.created_by;
              learn_from_task(app, s, ar.reference, t, std::move(trial));
              if (!ctx.progress(static_cast<double>(task + 1) / total, "task " + std::to_string(task + 1))) throw Cancelled();
            }
          }
        } catch (const Cancelled&) {
          if (!ctx.stopping()) app.repo.set_tuning_session_status(id, "waiting_for_trial", "");
          throw;
        }
        if (s.record.status == "running") app.repo.set_tuning_session_status(id, "waiting_for_trial", "");
        const auto rec = app.repo.get_tuning_session(id);
        Json result = tuning_session_to_json(*rec, app.repo.list_tuning_tasks(id));
        result["outcome"] = outcome;
        result["session_id"] = id;
        result["plots"] = {"iterations"};
        return JobOutput{result, {}};
      },
      [&app](const Json& p) {
        const auto session = app.repo.get_tuning_session(p.at("session_id"));
        if (!session) throw ApiError::unprocessable("tuning session does not exist", "params.session_id");
        double tasks = 0.0;
        const JobShape shape = schedule_shape(app, session->axis_id, p.at("schedule"), tasks);
        JobCost estimator;  // as iv_tuning and mdi_ilc, with θ of at most 64 parameters
        estimator.bytes = 8.0 * shape.samples * 4.0 * static_cast<double>(Json::parse(session->theta_json).size());
        estimator.seconds = tasks * shape.samples * 8.0 * 64.0 * 64.0 / kFlopsPerSecond;
        return trials_cost(shape, tasks, 3.0, "params.schedule") + estimator;
      }};
}

}  // namespace fftune::server::ff_jobs
