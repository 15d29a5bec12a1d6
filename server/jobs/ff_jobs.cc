#include "server/jobs/ff_jobs.h"

#include "server/jobs/kinds/ff_kinds.h"

namespace fftune::server {

void register_ff_jobs(JobRunner& runner, App& app) {
  runner.add_kind(ff_jobs::tuning_run_kind(app));
  runner.add_kind(ff_jobs::pipeline_kind(app));
  runner.add_kind(ff_jobs::ff_fit_kind(app));
  runner.add_kind(ff_jobs::deltaf_kind(app));
  runner.add_kind(ff_jobs::evaluate_kind(app));
  runner.add_kind(ff_jobs::tuning_kind(app, TuningMethod::kIvBasis));
  runner.add_kind(ff_jobs::tuning_kind(app, TuningMethod::kMdi));
  runner.add_kind(ff_jobs::compare_kind(app));
}

}  // namespace fftune::server

