#pragma once
/// @file
/// What the ILC job kinds (server/jobs/kinds/, ilc_kinds.h) share: the JSON of their learning
/// histories and α-segments, and the decimated Wigner–Ville maps they store.

#include <vector>

#include "core/ilc/learner.h"
#include "core/ilc/wigner_ville.h"
#include "server/json/json_util.h"

namespace fftune::server::ilc_jobs {

/// [{iteration, rms, max, …}] of a learning history (ilc_iteration_metrics per row).
Json history_json(const std::vector<IlcIteration>& history);
/// [{iteration, rms, max}] (per axis) of a session's history: what ilc_run and noilc answer
/// (IlcRunHistoryRow).
Json run_history_json(const std::vector<IlcIteration>& history);
/// [{time_s, start_s, end_s, frequency_hz, axis}] of detected α-segments.
Json segments_json(const std::vector<DetectedSegment>& segments);
/// A WVTF map decimated to at most `max_columns` time columns (max |value| per block, sign kept):
/// rows time (at T × block), columns frequency.
Signal wvtf_signal(const WignerVille& w, double T, Eigen::Index max_columns);

}  // namespace fftune::server::ilc_jobs
