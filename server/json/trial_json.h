#pragma once
/// @file
/// Trials in JSON and CSV (DESIGN.md "trial"):
///  - upload JSON: {"reference_id"?, "signals": {"e", "y"?, "r"?, "u_ff"?, "u_fb"?}, "applied"?: {…}}
///    (each signal [x…] or per channel [[ch0…], …]); e is required; r comes from the reference,
///    or "r", or y + e; y from r − e when absent;
///  - upload CSV: a header row naming the columns t?, r?, y?, e, u_ff?, u_fb? (channel i of a
///    MIMO axis as e_0, e_1, …), one row per sample; ?reference_id= in the query;
///  - output: metadata with "metrics" {"rms","max","two_norm"} (numbers for one channel, arrays
///    per channel otherwise), signals as JSON or CSV.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/stage/stage.h"
#include "server/json/json_util.h"
#include "server/json/trial_upload_reader.h"
#include "storage/records.h"

namespace fftune::server {

/// What an upload needs to know about its axis and (optional) reference.
struct TrialContext {
  const storage::AxisRecord& axis;
  const AxisModel& model;
  const storage::ReferenceRecord* reference;  ///< with signals, or nullptr
  const InputLimits& limits;
};

/// The signals a trial can carry, in storage order: r, y, e, u_ff, u_fb.
const std::vector<std::string>& trial_signal_names();

/// The most a trial's "applied" (what was applied: controller, session, notes) may hold,
/// serialized, and how deep it may nest: it is free-form, but bounded (issue 19: 150 MB and
/// 100 000 levels were stored verbatim).
inline constexpr std::size_t kMaxAppliedBytes = std::size_t{16} << 10;
inline constexpr int kMaxAppliedDepth = 16;
/// @throws ApiError 400 naming `field` unless `applied` is an object within those bounds.
void require_valid_applied(const Json& applied, const std::string& field = "applied");
/// How many channels the axis needs for that signal: plant outputs for r, y, e; plant inputs for
/// u_fb; u_ff as u_fb on a parallel structure, as r on a serial one.
int expected_channels(const std::string& signal, const TrialContext& context);

/// The one completion and check of every uploaded trial (JSON, CSV, .mat): `signals` by name
/// (N × channels each, e required); r from the reference, or given, or y + e; y = r − e when
/// absent; channels and lengths checked. Errors name `field_prefix` + the signal.
/// @throws ApiError 400.
storage::NewTrial trial_from_upload_signals(std::map<std::string, Eigen::MatrixXd> signals, const TrialContext& context,
                                            const std::string& field_prefix, const Json& applied);
/// @throws ApiError 400 naming the field (lengths, channels, non-finite values, missing e).
storage::NewTrial trial_from_upload_json(const Json& body, const TrialContext& context);
/// The same for a body read by read_trial_upload: its signals as read there, or, for a body
/// that went the DOM route, trial_from_upload_json. Same trial, same refusals.
/// @throws ApiError 400 as trial_from_upload_json.
storage::NewTrial trial_from_upload(TrialUploadBody upload, const TrialContext& context);
/// @param applied stored as the trial's "applied" (an object).
/// @throws ApiError 400 naming the column or the line.
storage::NewTrial trial_from_csv(const std::string& csv, const TrialContext& context, const Json& applied = Json::object());
/// A simulated trial of the virtual stage.
storage::NewTrial trial_from_simulation(const TrialSignals& signals, const TrialContext& context, const Json& applied);

/// {"rms","max","two_norm"} of the error (numbers for one channel, arrays otherwise).
Json error_metrics_json(const ErrorMetrics& metrics);
Json error_metrics_json(const Signal& e);
Json trial_to_json(const storage::TrialRecord& trial);
/// {"sample_time","length","r","y","e","u_ff","u_fb"} (the signals present).
Json trial_signals_to_json(const storage::TrialRecord& trial);
/// Signals as CSV, the one writer of every signal CSV the API hands out: a header row "t" and
/// each column's name (name_0, name_1, … for a multichannel signal), then one row per sample
/// (t = k·T) in shortest round-trip form; a column shorter than the longest is left empty there.
std::string signals_csv(const std::vector<std::pair<std::string, const Signal*>>& columns, double sample_time_s);
/// The trial's present signals (r, y, e, u_ff, u_fb) through signals_csv.
std::string trial_signals_to_csv(const storage::TrialRecord& trial);

/// A feedforward signal as CSV: "t,u_ff" (or u_ff_0, u_ff_1, … per channel), shortest round-trip
/// numbers. The one CSV form of every u_ff the API hands out (ILC and tuning sessions, controllers).
std::string feedforward_csv(const Signal& u);

/// The trial's signal of that name, or nullptr.
const Signal* find_signal(const storage::TrialRecord& trial, const std::string& name);

}  // namespace fftune::server
