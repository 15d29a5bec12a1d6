#pragma once
/// @file
/// ILC sessions between the API, the job runner and storage: a session's learner is rebuilt
/// from what is stored (parameters, the latest ILC signal, the iteration history, the status),
/// so that a daemon restart loses nothing; every learning step is stored in one transaction.

#include <memory>

#include "core/ilc/learner.h"
#include "server/app/app.h"

namespace fftune::server {

struct LoadedSession {
  storage::IlcSessionRecord record;
  AxisView axis;
  storage::ReferenceRecord reference;  ///< with signals
  std::unique_ptr<IlcLearner> learner;
};

/// @throws ApiError 404 if the session (or its axis/reference) no longer exists.
LoadedSession load_session(App& app, std::int64_t session_id);

/// What a session has learned so far, read from the store without building its learner: no
/// inversion or lifted solve runs (what GET …/feedforward and the session's plots need, on an
/// HTTP thread; docs/architecture.md).
struct StoredSession {
  storage::IlcSessionRecord record;
  AxisView axis;
  Signal learned;                                    ///< the ILC signal of the current iteration
  std::vector<storage::IlcIterationRecord> iterations;
};
/// @throws ApiError 404 as load_session.
StoredSession stored_session(App& app, std::int64_t session_id);
/// What the session issues for its next trial: the base controller's feedforward (if it has one)
/// plus the learned signal; equal to load_session(…).learner->feedforward() bit for bit
/// (IlcServiceTest). @throws ApiError as base_feedforward.
Signal issued_feedforward(App& app, const StoredSession& session);
/// The learning history of the stored iterations, as the learner holds it.
std::vector<IlcIteration> history_of(const StoredSession& session);

/// The feedforward applied underneath the learned signal in every trial of a session with
/// "base_controller_id" (a stored controller of the same axis, e.g. seed 000's acc/jerk/snap
/// fit): the controller's u_ff for the session's reference; an empty signal without one.
/// @throws ApiError 422 naming base_controller_id if the controller does not exist (any more),
///         400 if it is of another axis or cannot produce feedforward for the reference.
Signal base_feedforward(App& app, const Json& parameters, const AxisView& axis, const Reference& reference);

/// Learns from one trial measured with the session's current feedforward and stores it all
/// (trial, iteration, next ILC signal, status) atomically. `trial` is the record to store; its
/// "applied" is completed with the session id and iteration. `may_converge` false (a lab trial
/// whose applied u_ff differed from the one issued, accepted with accept_mismatch): the session
/// learns from it but is not declared converged by it.
/// @return the stored trial's id. @throws ApiError 409 if the session is not waiting for a
///         trial or another step was recorded first; 400 for a trial that does not fit.
std::int64_t learn_from_trial(App& app, LoadedSession& session, const TrialSignals& signals, storage::NewTrial trial, bool may_converge = true);

/// The TrialSignals of a stored-trial draft (missing u_ff/u_fb become zeros of the right shape).
TrialSignals trial_signals_of(const storage::NewTrial& trial, const AxisModel& axis);

}  // namespace fftune::server
