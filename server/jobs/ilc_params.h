#pragma once
/// @file
/// The typed params of the ILC job kinds (param_table.h): each kind's scalar fields once, with
/// the defaults of the core specs they fill (core/ilc/procedures.h, wigner_ville.h). The kinds'
/// validate and run (ilc_jobs.cc) parse with them; their schemas (ilc_job_schemas.cc) are
/// generated from them.
#include <optional>

#include "core/ilc/procedures.h"
#include "core/ilc/wigner_ville.h"
#include "server/jobs/param_table.h"
#include "server/json/enum_names.h"

namespace fftune::server::ilc_params {

/// What each learning phase of a search or tuning takes (the search's per-bandwidth learning).
const ParamTable<LearningSpec>& learning();
/// The α-segment detection rule of docs/algorithms.md (its lti_bandwidth_hz is the kind's).
const ParamTable<SegmentDetection>& detection();

/// q_bandwidth_search: start, step, last bandwidth, excitation and the learning per step.
const ParamTable<BandwidthSearchSpec>& bandwidth_search();

struct WvtfParams {
  int window = 64;                       ///< N_W (samples)
  SegmentDetection detection{0.0};       ///< lti_bandwidth_hz: the kind's required field
};
/// wvtf: the window and the detection rule.
const ParamTable<WvtfParams>& wvtf();

/// ltv_q_tuning: Ω*_LTI if known, the search's start and step otherwise, the WVTF window, the
/// candidate profiles, the learning and the detection. parse() leaves search.learning as the
/// core's default: the kind sets it to `learning`.
const ParamTable<LtvTuningSpec>& ltv_q_tuning();

struct NoilcParams {
  int iterations = 10;                   ///< trials on the virtual stage
  double we = 1.0;                       ///< W_e
  std::optional<double> wu;              ///< W_u; absent: chosen within the axis's input range
  double wdu = 0.0;                      ///< W_Δu
  double gamma = 1.0;
};
/// noilc: the weights of seed 003 Theorem 1 and the run's length.
const ParamTable<NoilcParams>& noilc();

}  // namespace fftune::server::ilc_params
