#pragma once
/// @file
/// What both backends check and compare when they import an axis's history (storage/history.h):
/// that a history is self-contained and its records pass the checks of their create_* calls,
/// where two versions of a record differ, and the words of the conflict error. No SQL here.

#include <string>
#include <utility>
#include <vector>

#include "storage/history.h"

namespace fftune::storage {

/// Checks a history before any transaction: every trial, session, job (axis_id), controller and
/// tuning session is on history.axis; every reference, trial and job a record names is in the
/// history; no two records of one kind share an id; no two ILC signals of one session share an
/// iteration; and each record passes the checks of its create_* call (trial signal lengths and
/// names, uniform reference signals, a controller's sample time and fit error, an evaluation's
/// rms and max_abs, a tuning session's method and stage, a job's status and progress).
/// @throws fftune::InvalidArgument with a field such as "trials[id 17].axis_id" or
///         "controllers[id 4].evaluations[id 9].trial_id", and a reason naming the values.
void require_importable_history(const AxisHistory& history);

/// True if two doubles are the same value: equal, or both NaN. A scalar column compares by value,
/// not by bits: SQLite stores a REAL -0.0 as 0 and reads back +0.0 (signals keep every bit).
bool same_value(double a, double b) noexcept;

/// True if two signals have the same sample time (bit for bit), shape and sample bytes.
bool same_signal(const Signal& a, const Signal& b) noexcept;

/// The first field in which two versions of a record differ ("" if none), e.g. "status",
/// "signals.e", "iterations[2].metrics_json", "evaluations". Signals compare by their bytes.
std::string first_difference(const AxisRecord& a, const AxisRecord& b);
std::string first_difference(const ReferenceRecord& a, const ReferenceRecord& b);
std::string first_difference(const TrialRecord& a, const TrialRecord& b);
std::string first_difference(const IlcSessionHistory& a, const IlcSessionHistory& b);
std::string first_difference(const JobHistory& a, const JobHistory& b);
std::string first_difference(const ControllerEvaluationRecord& a, const ControllerEvaluationRecord& b);
/// Includes the evaluations.
std::string first_difference(const ControllerHistory& a, const ControllerHistory& b);
std::string first_difference(const TuningSessionHistory& a, const TuningSessionHistory& b);

/// "KIND ID exists in the target with different content (FIELD differs)", e.g. "trial 17 exists in
/// the target with different content (metrics_json differs); nothing was imported".
std::string history_conflict_message(const char* kind, Id id, const std::string& field);

/// The highest id the history holds per id-numbered table (axes, references_, trials,
/// ilc_sessions, jobs, controllers, controller_evaluations, tuning_sessions); tables without a
/// record in the history are left out. Table names are constants, safe to paste into SQL.
std::vector<std::pair<const char*, Id>> highest_ids(const AxisHistory& history);

}  // namespace fftune::storage
