#pragma once
/// @file
/// The records fftune stores (DESIGN.md "Vocabulary"). Plain values; the JSON documents they
/// carry (an axis definition, a reference's parameters, a trial's "applied" and "metrics") are
/// opaque text to the storage layer — the server maps them (one JSON mapping per type).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/signal/signal.h"

namespace fftune::storage {

using Id = std::int64_t;

/// Who and when, stamped by the repository on every stored record.
struct Stamp {
  std::string created_at;  ///< ISO 8601 UTC with milliseconds, e.g. "2026-12-14T20:51:02.123Z"
  std::string created_by;  ///< user name ("local" until tokens exist)
};

/// Filters on a record's stamp, for the lists (the lab's history). Bounds are ISO 8601 UTC
/// strings in the stamps' own format, compared as text (which orders them in time).
struct StampFilter {
  std::optional<std::string> created_by;      ///< exact user name
  std::optional<std::string> created_from;    ///< created_at ≥ this
  std::optional<std::string> created_before;  ///< created_at < this
};

/// A named signal of a record (a trial's "e", a reference's "position"): N × channels float64,
/// stored as a binary blob with its length and channel count, read back bit-exact.
struct NamedSignal {
  std::string name;
  Signal signal;
};

// ---------------------------------------------------------------------------------------------
// Axes

struct NewAxis {
  std::string name;
  std::string preset;           ///< preset name, or empty for an explicit definition
  double sample_time_s = 0.0;
  int inputs = 0;
  int outputs = 0;
  std::string structure;        ///< "parallel" | "serial"
  std::string definition_json;  ///< the whole definition as the server normalized it
  std::string created_by;
};

struct AxisRecord {
  Id id = 0;
  std::string name;
  std::string preset;
  double sample_time_s = 0.0;
  int inputs = 0;
  int outputs = 0;
  std::string structure;
  std::string definition_json;
  Stamp stamp;
  std::string updated_at;  ///< ISO 8601 UTC; equals created_at until a PATCH
};

/// Fields a PATCH may change; unset fields are left as they are.
struct AxisUpdate {
  std::optional<std::string> name;
  std::optional<std::string> structure;
  std::optional<std::string> definition_json;
  std::optional<int> inputs;
  std::optional<int> outputs;
  std::optional<std::string> preset;
  std::optional<double> sample_time_s;
  /// Refuse (StorageError kConflict, naming them) if the axis has trials, ILC or tuning
  /// sessions, jobs or controllers — checked in the update's own transaction. Set for changes
  /// those records depend on: the preset, the sample time, the numbers of inputs and outputs.
  bool require_no_history = false;
};

struct AxisQuery {
  int limit = 50;   ///< 1 … 1000
  int offset = 0;
  std::optional<std::string> name;    ///< exact match
  std::optional<std::string> preset;  ///< exact match
};

// ---------------------------------------------------------------------------------------------
// References

struct NewReference {
  std::string name;
  std::string kind;         ///< "fourth_order" | "triangle" | "star" | "samples"
  double sample_time_s = 0.0;
  std::string params_json;  ///< the parameters as the server normalized them
  /// The signals: "position", "velocity", "acceleration", "jerk", "snap" (all the same length
  /// and channel count).
  std::vector<NamedSignal> signals;
  std::string created_by;
};

struct ReferenceRecord {
  Id id = 0;
  std::string name;
  std::string kind;
  double sample_time_s = 0.0;
  std::string params_json;
  std::int64_t length = 0;
  int channels = 0;
  std::vector<NamedSignal> signals;  ///< empty unless asked for
  Stamp stamp;
};

struct ReferenceQuery {
  int limit = 50;
  int offset = 0;
  std::optional<std::string> kind;
};

// ---------------------------------------------------------------------------------------------
// Trials

struct NewTrial {
  Id axis_id = 0;
  std::optional<Id> reference_id;
  std::string source;        ///< "sim" | "lab"
  std::string applied_json;  ///< what was applied (controller, ILC session and iteration, …)
  std::string metrics_json;  ///< {"rms":[…],"max":[…],"two_norm":[…]}
  double sample_time_s = 0.0;
  std::int64_t length = 0;
  /// "r", "y", "e", "u_ff", "u_fb" (same length; channels may differ).
  std::vector<NamedSignal> signals;
  std::string created_by;
};

struct TrialRecord {
  Id id = 0;
  Id axis_id = 0;
  std::optional<Id> reference_id;
  std::string source;
  std::string applied_json;
  std::string metrics_json;
  double sample_time_s = 0.0;
  std::int64_t length = 0;
  std::vector<NamedSignal> signals;  ///< empty unless asked for
  Stamp stamp;
};

struct TrialQuery {
  int limit = 50;
  int offset = 0;
  std::optional<Id> axis_id;
  std::optional<Id> reference_id;
  std::optional<std::string> source;
  StampFilter stamp;
};

// ---------------------------------------------------------------------------------------------
// ILC sessions (DESIGN.md "ILC session"): a learning loop on one axis and reference. The learned
// feedforward of every iteration (the "ILC signal") is stored; iteration j's signal is the one
// applied in trial j, and the signal with the highest iteration is the one to apply next.

struct NewIlcSession {
  Id axis_id = 0;
  Id reference_id = 0;
  std::string stage;          ///< "sim" | "lab"
  std::string algorithm;      ///< "model_inversion" | "tc_inversion" | "noilc"
  std::string settings_json;  ///< the normalized session parameters
  std::string status;         ///< initial status, normally "waiting_for_trial"
  Signal initial_signal = Signal::zeros(0, 1, 1.0);  ///< the learned signal of iteration 0 (zeros, usually)
  std::string created_by;
};

struct IlcSessionRecord {
  Id id = 0;
  Id axis_id = 0;
  Id reference_id = 0;
  std::string stage;
  std::string algorithm;
  std::string settings_json;
  std::string status;         ///< "waiting_for_trial" | "running" | "converged" | "diverged" | "stopped"
  std::string status_reason;
  int iteration = 0;          ///< trials learned from so far = index of the signal to apply next
  Stamp stamp;
  std::string updated_at;
};

/// One learned iteration: trial j was run with ILC signal j; learning produced signal j + 1.
struct IlcIterationRecord {
  int iteration = 0;
  Id trial_id = 0;
  std::string metrics_json;  ///< {"rms","max", "feedforward_max"} as the server writes them
  std::string created_at;
};

/// Everything one learning step writes, in one transaction.
struct IlcStep {
  int expected_iteration = 0;           ///< the session's iteration before this step (else kConflict)
  NewTrial trial;                       ///< the trial learned from (stored, linked to the iteration)
  std::string metrics_json;
  std::optional<Signal> next_signal;    ///< ILC signal j + 1 (absent when learning stopped, e.g. diverged)
  std::string status;                   ///< the session's status after the step
  std::string status_reason;
};

struct IlcSessionQuery {
  int limit = 50;
  int offset = 0;
  std::optional<Id> axis_id;
  std::optional<std::string> status;
  std::optional<std::string> algorithm;
  StampFilter stamp;
};

// ---------------------------------------------------------------------------------------------
// Jobs (DESIGN.md "job"): background computations with status, progress, result and named
// result signals (for plots and downloads). The queue lives in the database.

struct NewJob {
  std::string kind;
  std::string params_json;
  std::optional<Id> axis_id;  ///< the axis it concerns, if any (for listing and cascade delete)
  std::string created_by;
};

struct JobRecord {
  Id id = 0;
  std::string kind;
  std::string params_json;
  std::optional<Id> axis_id;
  std::string status;         ///< "queued" | "running" | "succeeded" | "failed" | "cancelled"
  double progress = 0.0;      ///< 0 … 1
  std::string message;
  std::string error;          ///< on failure
  std::string result_json;    ///< on success ("{}" before)
  bool cancel_requested = false;
  std::string worker;         ///< who runs (ran) it
  int attempts = 0;           ///< times it was claimed
  Stamp stamp;
  std::string started_at;     ///< empty until claimed
  std::string finished_at;    ///< empty until terminal
  std::string updated_at;
  /// When the worker's lease runs out unless renewed (ISO 8601 UTC with milliseconds); "" unless
  /// running. Real wall-clock time, not the repository's injected Clock: the process's system
  /// clock for SQLite, the database server's clock for PostgreSQL (so that daemons on different
  /// hosts agree).
  std::string lease_expires_at;
};

struct JobQuery {
  int limit = 50;
  int offset = 0;
  std::optional<std::string> kind;
  std::optional<std::string> status;
  std::optional<Id> axis_id;
  StampFilter stamp;
};

enum class CancelOutcome {
  kCancelled,       ///< it was queued: now cancelled
  kRequested,       ///< it is running: the flag is set, the worker stops at its next progress report
  kAlreadyFinished, ///< it had already reached a terminal state
  kNotFound,
};

// ---------------------------------------------------------------------------------------------
// Controllers (DESIGN.md "controller"): candidate feedforward controllers. The structure and
// parameters (definition_json) are opaque text here; the server maps them to core values.

struct NewController {
  Id axis_id = 0;
  std::string kind;               ///< "basis" | "basis+deltaf" | "iv_basis" | "mdi" | "zpetc" | "zmetc" | "nmpzitc" | "ilc_signal"
  std::string name;
  double sample_time_s = 0.0;
  std::string definition_json;    ///< structure and parameters, as the server wrote them
  std::string provenance_json;    ///< {"job_id","ilc_session_id","iteration","trial_ids":[…],"reference_id",…}
  std::optional<Id> job_id;       ///< the job that produced it (kept when the job is deleted: SET NULL)
  std::optional<double> fit_error;  ///< e.g. the residual RMS of the fit, in the target's unit
  std::vector<NamedSignal> signals; ///< e.g. "u_ff" of an "ilc_signal" controller
  std::string created_by;
};

struct ControllerRecord {
  Id id = 0;
  Id axis_id = 0;
  std::string kind;
  std::string name;
  double sample_time_s = 0.0;
  std::string definition_json;
  std::string provenance_json;
  std::optional<Id> job_id;
  std::optional<double> fit_error;
  /// The RMS error (channel 0) of the newest evaluation, and how many there are.
  std::optional<double> evaluated_rms;
  int evaluation_count = 0;
  Stamp stamp;
};

/// One evaluation: the controller's feedforward applied on one reference (a trial).
struct NewControllerEvaluation {
  Id controller_id = 0;
  Id reference_id = 0;
  std::optional<Id> trial_id;   ///< the trial it ran as, if stored
  std::optional<Id> job_id;
  double rms = 0.0;             ///< channel 0, output unit
  double max_abs = 0.0;
  std::string metrics_json;     ///< the whole metrics object
};

struct ControllerEvaluationRecord {
  Id id = 0;
  Id controller_id = 0;
  Id reference_id = 0;
  std::optional<Id> trial_id;
  std::optional<Id> job_id;
  double rms = 0.0;
  double max_abs = 0.0;
  std::string metrics_json;
  std::string created_at;
};

enum class ControllerOrder {
  kNewest,         ///< id descending (default)
  kFitError,       ///< fit_error ascending, controllers without one last, then id descending
  kEvaluatedRms,   ///< evaluated_rms ascending, never-evaluated last, then id descending
};

struct ControllerQuery {
  int limit = 50;
  int offset = 0;
  std::optional<Id> axis_id;
  std::optional<std::string> kind;
  std::optional<Id> job_id;
  ControllerOrder order = ControllerOrder::kNewest;
  StampFilter stamp;
};

// ---------------------------------------------------------------------------------------------
// Tuning sessions: iterative feedforward tuning task by task (IV basis, polynomial basis, MDI;
// seeds 001 and 003) on the virtual or the lab stage. Unlike an ILC session each task may run
// another reference; the state is the parameter vector θ, stored with every task.

struct NewTuningSession {
  Id axis_id = 0;
  std::string method;           ///< "iv" | "basis" | "mdi"
  std::string stage;            ///< "sim" | "lab"
  std::string settings_json;    ///< the normalized parameters
  std::string theta_json;       ///< θ of the first task (a JSON array, zeros usually)
  std::string status;           ///< initial status, normally "waiting_for_trial"
  std::string created_by;
};

struct TuningSessionRecord {
  Id id = 0;
  Id axis_id = 0;
  std::string method;
  std::string stage;
  std::string settings_json;
  std::string theta_json;       ///< θ for the next task
  std::string status;           ///< "waiting_for_trial" | "running" | "stopped" | "diverged"
  std::string status_reason;
  int iteration = 0;            ///< tasks learned from so far
  Stamp stamp;
  std::string updated_at;
};

/// One task learned from: the trial ran with theta_json on reference_id; the update gave the
/// session's next θ.
struct TuningTaskRecord {
  int iteration = 0;
  Id reference_id = 0;
  Id trial_id = 0;
  std::string theta_json;       ///< θ the task ran with
  std::string metrics_json;     ///< {"rms","max","condition_number"} as the server writes them
  std::string created_at;
};

/// Everything one tuning step writes, in one transaction.
struct TuningStep {
  int expected_iteration = 0;   ///< the session's iteration before this step (else kConflict)
  NewTrial trial;               ///< stored; its reference_id is the task's reference (required)
  std::string task_theta_json;  ///< θ the task ran with
  std::string metrics_json;
  std::string next_theta_json;  ///< the session's θ after the step
  std::string status;           ///< the session's status after the step
  std::string status_reason;
};

struct TuningSessionQuery {
  int limit = 50;
  int offset = 0;
  std::optional<Id> axis_id;
  std::optional<std::string> status;
  std::optional<std::string> method;
  StampFilter stamp;
};

// ---------------------------------------------------------------------------------------------
// API tokens (DESIGN.md "Users, tokens, roles"). The server makes the secret, hashes it with a
// salt and hands the secret to the user once; storage keeps only the record below — never the
// secret — and compares nothing itself.

struct NewToken {
  std::string key_id;       ///< public identifier of the token (the part of it before the secret), unique
  std::string user;         ///< whose it is: becomes created_by of what the token creates
  std::string role;         ///< "read" | "write" | "admin", stored as given
  std::string salt_hex;     ///< the salt, hex
  std::string hash_hex;     ///< hash(salt, secret), hex
  std::string expires_at;   ///< ISO 8601 UTC, or "" for never
  std::string created_by;   ///< who created it
};

struct TokenRecord {
  Id id = 0;
  std::string key_id;
  std::string user;
  std::string role;
  std::string salt_hex;
  std::string hash_hex;
  std::string created_at;   ///< stamped by the repository's clock
  std::string created_by;
  std::string expires_at;   ///< "" never
  std::string revoked_at;   ///< "" not revoked
};

// ---------------------------------------------------------------------------------------------

/// One page of a list, newest first, and the total count of matching records.
template <typename Record>
struct Page {
  std::vector<Record> items;
  std::int64_t total = 0;
};

}  // namespace fftune::storage
