#pragma once
/// @file
/// What `fftuned import` checks of a history before it writes anything: every record passes the
/// rules the API applies when it creates one (issue 19: an axis of order 5000, a trial 30× the
/// sample limit, a negative sample time, an unknown status and a trial whose "applied" nested
/// 100 000 arrays — which crashed GET /trials/1 on every restart — all imported cleanly). The
/// first bad record refuses the whole file.
///
/// The rules, record by record (each through the function the API uses, where there is one):
///  - axis: its definition builds (axis_model_from_definition, with the daemon's InputLimits:
///    model order, channels) and agrees with the record's preset, sample time, inputs, outputs
///    and structure;
///  - references: a known kind, a sample time in range (require_sample_time's), 1 … max_samples
///    samples and 1 … max_channels channels, the five derivative signals of that shape;
///  - trials: source sim or lab, the axis's sample time, 1 … max_samples samples, known signal
///    names of that length and at most as many channels as the axis has;
///  - ILC and tuning sessions, jobs, controllers: known stage, algorithm, method, kind and status
///    (the sets the API answers with); job params without fields their kind's schema does not
///    describe; controller definitions that decode; θ finite;
///  - every stored JSON document (params, results, settings, definitions, "applied", metrics):
///    an object (or θ's array) nested at most 64 deep, of at most kMaxDocumentBytes (applied
///    at most kMaxAppliedBytes, as the API takes it).

#include <cstddef>

#include "server/io/history_archive.h"
#include "server/json/json_util.h"
#include "server/json/trial_json.h"
#include "storage/history.h"

namespace fftune::server {

inline constexpr std::size_t kMaxDocumentBytes = std::size_t{64} << 20;

/// @throws HistoryArchiveError naming the first record that breaks a rule, its field and why.
void validate_history_records(const storage::AxisHistory& history, const InputLimits& limits);

}  // namespace fftune::server
