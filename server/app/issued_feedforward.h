#pragma once
/// @file
/// The feedforward a lab session issues, as part of the contract with the rig (issue 21): every
/// `GET …/feedforward` of an ILC or tuning session answers an identifier of what it issued and
/// the SHA-256 of its samples, and the trial uploaded after it must say what the rig applied —
/// its `u_ff` (compared with what was issued) or that identifier. A trial run without the
/// feedforward (the issued 15.5 N, the rig applied nothing) was accepted and the session declared
/// itself converged at 942 nm: the error had not changed.

#include <optional>
#include <string>

#include "core/signal/signal.h"
#include "server/http/request.h"
#include "server/json/json_util.h"
#include "storage/records.h"

namespace fftune::server {

/// An applied u_ff within this fraction of the issued one's peak (and 1e-12 of its unit, for an
/// all-zero issue) is the issued one: a float32 or 16-bit DAC log of it stays well within.
inline constexpr double kAppliedFeedforwardTolerance = 1e-3;

/// What a session issued for the next trial.
struct IssuedFeedforward {
  std::string id;      ///< "ilc-<session>-<iteration>" or "tuning-<session>-<iteration>-<reference>"
  std::string digest;  ///< SHA-256 (hex) of the samples: float64 little-endian, channel after channel
  Json to_json() const { return {{"feedforward_id", id}, {"digest", digest}}; }
};

/// The issue of an ILC session's iteration, or of a tuning session's task on a reference.
IssuedFeedforward issued_ilc(std::int64_t session, int iteration, const Signal& u);
IssuedFeedforward issued_tuning(std::int64_t session, int iteration, std::int64_t reference, const Signal& u);

/// What the upload says it applied.
struct AppliedClaim {
  std::optional<std::string> feedforward_id;  ///< "feedforward_id" of the body (JSON) or query (CSV, .mat)
  std::optional<Signal> u_ff;                 ///< the u_ff it uploaded
  bool accept_mismatch = false;               ///< "accept_mismatch": true
};

/// The claim of a lab upload: the JSON body's "feedforward_id" and "accept_mismatch", or the
/// same query parameters for a CSV or .mat body (u_ff is added by the caller from the trial's
/// signals). @throws ApiError 400 naming the field for a wrong type.
AppliedClaim applied_claim(const Request& req, bool json_body, const Json& body);

/// The verdict on an upload.
struct AppliedCheck {
  bool mismatch = false;       ///< accepted with accept_mismatch although it differs
  double max_deviation = 0.0;  ///< max |u_applied − u_issued| (0 without an uploaded u_ff)
  std::string warning;         ///< for the answer and the trial's `applied`
  /// Fields for the stored trial's `applied`: feedforward_id, digest, and the mismatch if any.
  Json applied_json(const IssuedFeedforward& issued) const;
};

/// Checks the claim against what was issued.
/// @throws ApiError 400 (field "u_ff") when the upload says neither what it applied nor which
///         issue it ran; 409 naming signals.u_ff when its u_ff differs from the issued one beyond
///         the tolerance, or "feedforward_id" when it names another issue — unless accept_mismatch
///         (then the check reports the mismatch).
AppliedCheck check_applied(const AppliedClaim& claim, const Signal& issued_u, const IssuedFeedforward& issued);

/// check_applied for a lab upload about to be stored: the claim completed with the trial's own
/// u_ff when it has one, and the verdict's fields merged into the trial's `applied`.
/// @throws as check_applied.
AppliedCheck check_and_record_applied(storage::NewTrial& trial, AppliedClaim claim, const Signal& issued_u, const IssuedFeedforward& issued);

}  // namespace fftune::server
