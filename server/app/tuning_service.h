#pragma once
/// @file
/// Tuning sessions (iterative feedforward tuning task by task: IV basis, polynomial basis, MDI)
/// between the API, the job runner and storage. The tuner is rebuilt from what is stored (the
/// normalized parameters and θ), so a restart loses nothing; every step is stored in one
/// transaction (trial, task, next θ, status). On the lab stage the rig asks for the feedforward
/// of the reference it will run next and uploads the trial it measured; on the virtual stage a
/// `tuning_run` job does both.
///
/// Parameters (POST /axes/{id}/tuning-sessions):
///   {"method": "iv"|"basis"|"mdi", "stage": "sim"|"lab", "terms"?, "estimator"?:
///    "instrumental_variable"|"least_squares", "bootstrap_iterations"?, "taps"?, "we"?, "wu"?,
///    "wdu"?, "u_limit" (required on the lab stage), "max_tasks"? (default 50),
///    "divergence_growth"? (default 3: a task whose RMS error exceeds 3 × the best earlier task on
///    the same reference — or the first task's, on a new reference — marks the session diverged)}
#include <memory>

#include "core/ff/procedures.h"
#include "server/app/app.h"

namespace fftune::server {

/// @throws ApiError 400 naming the field.
Json normalize_tuning_parameters(const Json& body, const AxisView& axis);
TuningSpec tuning_spec_from_json(const Json& parameters);

struct LoadedTuning {
  storage::TuningSessionRecord record;
  AxisView axis;
  std::unique_ptr<IterativeTuner> tuner;
};

/// @throws ApiError 404 if the session (or its axis) no longer exists.
LoadedTuning load_tuning(App& app, std::int64_t session_id);

/// What tuning_feedforward does with a feedforward above u_limit (the stage never gets it).
enum class OverLimit {
  kRefuse,        ///< ApiError 409, the session unchanged: a read (GET …/feedforward) never writes
  kMarkDiverged,  ///< the session is marked diverged, then ApiError 409: a run the caller started
};

/// The feedforward of the session's current θ for a reference of its axis, refused above
/// u_limit as `over_limit` says. @throws ApiError 400 naming `field` for a reference that does
/// not fit; 409 above u_limit.
Signal tuning_feedforward(App& app, LoadedTuning& session, const storage::ReferenceRecord& reference, const std::string& field,
                          OverLimit over_limit);

/// Learns from one task run with the session's feedforward on `reference` and stores it all.
/// @return the stored trial's id. @throws ApiError 409 if the session is not waiting for a trial
///         or another step got there first; 400 for a trial that does not fit.
std::int64_t learn_from_task(App& app, LoadedTuning& session, const storage::ReferenceRecord& reference, const TrialSignals& signals,
                             storage::NewTrial trial);

/// {"id","axis_id","method","stage","parameters","status","status_reason","iteration","theta",
///  "history":[{"iteration","reference_id","trial_id","rms","max","condition_number","theta"}]}
Json tuning_session_to_json(const storage::TuningSessionRecord& s, const std::vector<storage::TuningTaskRecord>& tasks);

}  // namespace fftune::server
