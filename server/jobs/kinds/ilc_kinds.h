#pragma once
/// @file
/// The ILC job kinds, one file each in server/jobs/kinds/ (registered by server/jobs/ilc_jobs.cc
/// register_ilc_jobs).

#include "server/jobs/job_runner.h"

namespace fftune::server { struct App; }

namespace fftune::server::ilc_jobs {

JobKind ilc_run_kind(App& app);
JobKind q_bandwidth_search_kind(App& app);
JobKind wvtf_kind(App& app);
JobKind ltv_q_tuning_kind(App& app);
JobKind noilc_kind(App& app);

}  // namespace fftune::server::ilc_jobs
