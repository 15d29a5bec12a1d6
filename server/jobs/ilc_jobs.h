#pragma once
/// @file
/// The ILC job kinds: ilc_run (a session on the virtual stage), q_bandwidth_search, wvtf,
/// ltv_q_tuning and noilc (DESIGN.md "Job kinds"; result fields as "Result fields other programs
/// rely on").

#include "server/app/app.h"
#include "server/jobs/job_runner.h"

namespace fftune::server {

void register_ilc_jobs(JobRunner& runner, App& app);

}  // namespace fftune::server
