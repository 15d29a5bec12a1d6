#pragma once
/// @file
/// The feedforward job kinds, one file each in server/jobs/kinds/ (registered by
/// server/jobs/ff_jobs.cc register_ff_jobs).

#include "core/ff/procedures.h"
#include "server/jobs/job_runner.h"

namespace fftune::server { struct App; }

namespace fftune::server::ff_jobs {

JobKind pipeline_kind(App& app);
JobKind ff_fit_kind(App& app);
JobKind deltaf_kind(App& app);
JobKind evaluate_kind(App& app);
JobKind tuning_kind(App& app, TuningMethod method);
JobKind compare_kind(App& app);
JobKind tuning_run_kind(App& app);

}  // namespace fftune::server::ff_jobs
