#pragma once
/// @file
/// The typed params of the feedforward job kinds (param_table.h): each kind's scalar fields once,
/// with the defaults of the core specs they fill (core/ff/procedures.h, mdi.h, iv_tuning.h). The
/// kinds (server/jobs/kinds/) parse with them; their schemas (ff_job_schemas.cc) are generated
/// from them. Ranges, schedules, targets and basis terms keep their own readers
/// (ff_job_support.h).
#include "core/ff/iv_tuning.h"
#include "core/ff/mdi.h"
#include "core/ff/procedures.h"
#include "server/jobs/param_table.h"
#include "server/json/enum_names.h"

namespace fftune::server::ff_params {

/// iv_tuning (estimator, bootstrap_iterations, u_limit) or mdi_ilc (estimator, taps, we, wu, wdu,
/// structure, u_limit). parse() fills the method's settings; the kind copies the estimator to
/// the other.
const ParamTable<TuningSpec>& tuning(TuningMethod method);

/// pipeline: ilc_iterations, pad_references, pole_margin, deltaf_selection.
const ParamTable<PipelineSpec>& pipeline();

/// compare: the NOILC weights, the MDI taps and structure, noilc_within_range.
const ParamTable<CompareSpec>& compare();

}  // namespace fftune::server::ff_params
