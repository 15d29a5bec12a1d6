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
};

// ---------------------------------------------------------------------------------------------

/// One page of a list, newest first, and the total count of matching records.
template <typename Record>
struct Page {
  std::vector<Record> items;
  std::int64_t total = 0;
};

}  // namespace fftune::storage
