#pragma once
/// @file
/// What every backend checks before it writes, and the words of the errors every backend raises:
/// shared by the SQLite and the PostgreSQL backend so that both refuse the same input with the
/// same exception and the same message. No SQL here: what needs the database (does axis N exist?)
/// stays in the backends, which only word their errors through these functions.

#include <algorithm>
#include <string>
#include <vector>

#include "storage/records.h"
#include "storage/repository.h"

namespace fftune::storage {

// ---------------------------------------------------------------------------------------------
// Checks of records (before any transaction; nothing is written when they throw)

/// @throws fftune::InvalidArgument("signals") if two signals share a name.
void require_unique_names(const std::vector<NamedSignal>& signals);

/// A reference's signals share one length and channel count.
/// @throws fftune::InvalidArgument("signals.NAME") naming the first that differs; ("signals") for
///         two signals with one name.
void require_uniform_shape(const std::vector<NamedSignal>& signals);

/// A trial's signals share its length (their channel counts may differ).
/// @throws fftune::InvalidArgument("signals.NAME") if a signal's length differs from trial.length;
///         ("signals") if two signals share a name.
void require_valid_trial(const NewTrial& trial);

/// A metric that is a non-negative magnitude: NaN and negative values are refused (SQLite would
/// store a NaN as NULL, so both backends refuse it); +inf (a diverged run) is a value.
/// @throws fftune::InvalidArgument(field).
void require_magnitude(double value, const char* field);

/// @throws fftune::InvalidArgument("sample_time_s") unless finite and > 0; ("fit_error") if set
///         and NaN or negative; ("signals") if two signals share a name.
void require_valid_controller(const NewController& controller);

/// @throws fftune::InvalidArgument("method") unless "iv", "basis" or "mdi"; ("stage") unless
///         "sim" or "lab" (the schema's CHECK sets, refused before the database would answer
///         kConflict).
void require_valid_tuning_session(const NewTuningSession& session);

/// @throws fftune::InvalidArgument("trial.reference_id") if a tuning step's trial has no reference.
void require_tuning_step_reference(const TuningStep& step);

/// @throws fftune::InvalidArgument("limit") unless 1 … 10000 (list_axis_evaluations).
void require_evaluation_limit(int limit);

/// @throws fftune::InvalidArgument("key_id" / "user" / "salt_hex" / "hash_hex") if one is empty (a
///         token without them could never be looked up or checked).
void require_valid_token(const NewToken& token);

/// @throws std::invalid_argument unless status is "succeeded", "failed" or "cancelled" (a
///         programming error of the job runner).
void require_terminal_status(const std::string& status);

/// True for "succeeded", "failed" and "cancelled".
bool is_terminal_status(const std::string& status);

/// @throws std::invalid_argument naming the method (what) unless lease_ms > 0.
void require_positive_lease(long long lease_ms, const char* what);

/// True if the update changes anything.
bool has_any_field(const AxisUpdate& update);

/// Applies the set fields of `update` to `axis` and stamps it `updated_at`.
void apply_update(AxisRecord& axis, const AxisUpdate& update, const std::string& updated_at);

/// limit clamped to 1 … 1000 (the server validates user input before; storage never fails on it).
inline int clamp_limit(int limit) { return std::clamp(limit, 1, 1000); }
/// offset clamped to ≥ 0.
inline int clamp_offset(int offset) { return std::max(offset, 0); }

// ---------------------------------------------------------------------------------------------
// Error texts (StorageError messages; tests and the server's 409 details rely on them)

/// "WHAT ID does not exist (WRITE not stored)", e.g. "axis 3 does not exist (trial not stored)".
std::string missing_row_message(const char* what, Id id, const char* write);

/// "WHAT N does not exist", e.g. "ILC session 4 does not exist".
std::string missing_session_message(const char* what, Id session_id);

/// "WHAT N is at iteration M, not K" (another step got there first).
std::string stale_iteration_message(const char* what, Id session_id, long long iteration, int expected);

/// The InvalidArgument("trial.axis_id") reason of a step's trial on another axis.
std::string trial_on_other_axis_reason(Id trial_axis_id, const char* what, Id session_id, Id session_axis_id);

/// "job N does not exist".
std::string missing_job_message(Id id);

/// "job N is STATUS, not running (not finished by WORKER)".
std::string job_not_running_message(Id id, const std::string& status, const std::string& worker);

/// "job N is running under HOLDER, not WORKER (its lease expired and it was handed on; not finished)".
std::string job_held_by_other_message(Id id, const std::string& holder, const std::string& worker);

/// requeue_expired_jobs' texts: the message of a cancelled job, the error of a failed one, the
/// message of a re-queued one; each names the worker whose lease expired.
std::string lease_expired_cancel_message(const std::string& worker);
std::string lease_expired_failure(const std::string& worker, int attempts);
std::string lease_expired_requeue_message(const std::string& worker);

/// The kConflict of an update with require_no_history on an axis that has `dependents` ("trials",
/// "ILC sessions", …): "axis N has trials and jobs; its preset, sample time and numbers of inputs
/// and outputs are fixed once it has a history (create a new axis instead)".
StorageError history_conflict(Id axis_id, const std::vector<std::string>& dependents);

/// "token key_id "K" already exists (token not stored)".
std::string token_exists_message(const std::string& key_id);

}  // namespace fftune::storage
