#include "server/jobs/ilc_jobs.h"

#include "server/jobs/kinds/ilc_kinds.h"

namespace fftune::server {

void register_ilc_jobs(JobRunner& runner, App& app) {
  runner.add_kind(ilc_jobs::ilc_run_kind(app));
  runner.add_kind(ilc_jobs::q_bandwidth_search_kind(app));
  runner.add_kind(ilc_jobs::wvtf_kind(app));
  runner.add_kind(ilc_jobs::ltv_q_tuning_kind(app));
  runner.add_kind(ilc_jobs::noilc_kind(app));
}

}  // namespace fftune::server
