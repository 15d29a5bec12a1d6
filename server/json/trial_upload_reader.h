#pragma once
/// @file
/// The JSON body of a trial upload, {"reference_id"?, "signals": {"e": […], …}, "applied"?},
/// read with its signal arrays parsed straight into sample buffers (issue 8: a 10⁵-sample
/// trial of four signals is 9.5 MB and 400 000 numbers).
///
/// Why by hand: nlohmann's lexer copies every character into its token buffers and converts
/// each number with strtod; through nlohmann::json::sax_parse with a handler that does nothing
/// it takes as long as the DOM parse (95 ms for that body, docs/performance.md), so no SAX
/// handler can bring the upload under 100 ms. The reader here scans the signal arrays itself
/// (std::from_chars, correctly rounded as strtod is) and leaves all other JSON to nlohmann.
///
/// It takes only bodies whose result it can guarantee to be the DOM route's: a JSON object with
/// one "signals" member holding known signal names (no escapes, no repeats), each a non-empty
/// array of numbers or of equally long non-empty arrays of numbers within the limits, every
/// number in JSON's grammar and in the double range; the rest of the body (with "signals": {}
/// in place of the signals) goes through parse_object. For every other body — malformed JSON,
/// wrong types, ragged channels, 1e400, a value the reader does not handle — it gives up and
/// returns the whole body as parse_object reads it, and the upload goes the DOM route
/// (trial_from_upload_json): every refusal, message and field, is that route's. One refusal is
/// made here, in that route's words: a signal longer than the sample limit (counted, not stored),
/// so that an oversized upload is refused without building its DOM. A body with a second fault
/// that the DOM route would name first gets this one instead.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>

#include "server/json/json_util.h"

namespace fftune::server {

/// A trial upload body, read once.
struct TrialUploadBody {
  /// With `signals` set: the body with "signals": {} in place of the signals; otherwise the
  /// whole body as parse_object gives it.
  Json body;
  /// Each uploaded signal as as_channels reads it (N × channels, bit for bit), by name; empty
  /// when the body is to go the DOM route.
  std::optional<std::map<std::string, Eigen::MatrixXd>> signals;
};

/// Reads an upload body, its signal arrays by hand where it can (see the file comment).
/// @throws ApiError 400 as parse_object for a body that is not a JSON object.
TrialUploadBody read_trial_upload(const std::string& body, const InputLimits& limits);

}  // namespace fftune::server
