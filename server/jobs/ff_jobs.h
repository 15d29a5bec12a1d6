#pragma once
/// @file
/// The feedforward job kinds (DESIGN.md "Job kinds"; result fields as "Result fields other
/// programs rely on"): pipeline (seed 000's whole procedure), ff_fit, deltaf_search, evaluate,
/// iv_tuning, mdi_ilc and compare. Each stores the candidate controllers it produces, with
/// provenance (the job, the reference, the ILC session and iteration it came from).

#include "server/app/app.h"
#include "server/jobs/job_runner.h"

namespace fftune::server {

void register_ff_jobs(JobRunner& runner, App& app);

}  // namespace fftune::server
