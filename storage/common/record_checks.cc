#include "storage/common/record_checks.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string_view>

#include "core/common/error.h"

namespace fftune::storage {

namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

template <std::size_t N>
void require_one_of(const std::string& value, const std::array<std::string_view, N>& allowed, const char* field) {
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
  std::string list;
  for (const std::string_view name : allowed) list += (list.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  throw InvalidArgument(field, "is \"" + value + "\", must be one of " + list);
}

// The closed sets of the tuning_sessions CHECK constraints (migration 4 of both backends).
constexpr std::array<std::string_view, 3> kTuningMethods = {"iv", "basis", "mdi"};
constexpr std::array<std::string_view, 2> kStages = {"sim", "lab"};

}  // namespace

void require_unique_names(const std::vector<NamedSignal>& signals) {
  std::set<std::string> names;
  for (const NamedSignal& named : signals) {
    FFTUNE_CHECK_ARG(names.insert(named.name).second, "signals", "two signals are named \"" + named.name + "\"");
  }
}

void require_uniform_shape(const std::vector<NamedSignal>& signals) {
  require_unique_names(signals);
  if (signals.empty()) return;
  const Signal& first = signals.front().signal;
  for (const NamedSignal& named : signals) {
    FFTUNE_CHECK_ARG(named.signal.length() == first.length() && named.signal.channels() == first.channels(),
                     "signals." + named.name,
                     std::to_string(named.signal.length()) + " samples x " + std::to_string(named.signal.channels()) +
                         " channels differ from \"" + signals.front().name + "\" (" + std::to_string(first.length()) +
                         " x " + std::to_string(first.channels()) + ")");
  }
}

void require_valid_trial(const NewTrial& trial) {
  require_unique_names(trial.signals);
  for (const NamedSignal& named : trial.signals) {
    FFTUNE_CHECK_ARG(named.signal.length() == trial.length, "signals." + named.name,
                     "has " + std::to_string(named.signal.length()) + " samples, the trial has length " +
                         std::to_string(trial.length));
  }
}

void require_magnitude(double value, const char* field) {
  FFTUNE_CHECK_ARG(!std::isnan(value) && value >= 0.0, field, "must be a non-negative number, got " + number(value));
}

void require_valid_controller(const NewController& controller) {
  FFTUNE_CHECK_ARG(std::isfinite(controller.sample_time_s) && controller.sample_time_s > 0.0, "sample_time_s",
                   "must be finite and > 0, got " + number(controller.sample_time_s));
  if (controller.fit_error) require_magnitude(*controller.fit_error, "fit_error");
  require_unique_names(controller.signals);
}

void require_valid_tuning_session(const NewTuningSession& session) {
  require_one_of(session.method, kTuningMethods, "method");
  require_one_of(session.stage, kStages, "stage");
}

void require_tuning_step_reference(const TuningStep& step) {
  FFTUNE_CHECK_ARG(step.trial.reference_id.has_value(), "trial.reference_id",
                   "is missing: a tuning task's trial must name the reference it ran");
}

void require_evaluation_limit(int limit) {
  FFTUNE_CHECK_ARG(limit >= 1 && limit <= 10000, "limit", "must be 1 … 10000, got " + std::to_string(limit));
}

void require_valid_token(const NewToken& token) {
  FFTUNE_CHECK_ARG(!token.key_id.empty(), "key_id", "must not be empty");
  FFTUNE_CHECK_ARG(!token.user.empty(), "user", "must not be empty");
  FFTUNE_CHECK_ARG(!token.salt_hex.empty(), "salt_hex", "must not be empty");
  FFTUNE_CHECK_ARG(!token.hash_hex.empty(), "hash_hex", "must not be empty");
}

bool is_terminal_status(const std::string& status) {
  return status == "succeeded" || status == "failed" || status == "cancelled";
}

void require_terminal_status(const std::string& status) {
  if (!is_terminal_status(status)) {
    throw std::invalid_argument("finish_job: status must be \"succeeded\", \"failed\" or \"cancelled\", not \"" +
                                status + "\"");
  }
}

void require_positive_lease(long long lease_ms, const char* what) {
  if (lease_ms <= 0) {
    throw std::invalid_argument(std::string(what) + ": lease must be > 0 ms, got " + std::to_string(lease_ms));
  }
}

std::string missing_row_message(const char* what, Id id, const char* write) {
  return std::string(what) + " " + std::to_string(id) + " does not exist (" + write + " not stored)";
}

std::string missing_session_message(const char* what, Id session_id) {
  return std::string(what) + " " + std::to_string(session_id) + " does not exist";
}

std::string stale_iteration_message(const char* what, Id session_id, long long iteration, int expected) {
  return std::string(what) + " " + std::to_string(session_id) + " is at iteration " + std::to_string(iteration) +
         ", not " + std::to_string(expected);
}

std::string trial_on_other_axis_reason(Id trial_axis_id, const char* what, Id session_id, Id session_axis_id) {
  return "is " + std::to_string(trial_axis_id) + ", " + what + " " + std::to_string(session_id) + " is on axis " +
         std::to_string(session_axis_id);
}

std::string missing_job_message(Id id) { return "job " + std::to_string(id) + " does not exist"; }

std::string job_not_running_message(Id id, const std::string& status, const std::string& worker) {
  return "job " + std::to_string(id) + " is " + status + ", not running (not finished by " + worker + ")";
}

std::string job_held_by_other_message(Id id, const std::string& holder, const std::string& worker) {
  return "job " + std::to_string(id) + " is running under " + holder + ", not " + worker +
         " (its lease expired and it was handed on; not finished)";
}

std::string lease_expired_cancel_message(const std::string& worker) {
  return "cancelled (the lease of worker " + worker + " expired)";
}

std::string lease_expired_failure(const std::string& worker, int attempts) {
  return "lease of worker " + worker + " expired after " + std::to_string(attempts) + " attempts";
}

std::string lease_expired_requeue_message(const std::string& worker) {
  return "re-queued: the lease of worker " + worker + " expired";
}

std::string token_exists_message(const std::string& key_id) {
  return "token key_id \"" + key_id + "\" already exists (token not stored)";
}

bool has_any_field(const AxisUpdate& update) {
  return update.name || update.structure || update.definition_json || update.inputs || update.outputs || update.preset || update.sample_time_s;
}

void apply_update(AxisRecord& axis, const AxisUpdate& update, const std::string& updated_at) {
  if (update.name) axis.name = *update.name;
  if (update.structure) axis.structure = *update.structure;
  if (update.definition_json) axis.definition_json = *update.definition_json;
  if (update.inputs) axis.inputs = *update.inputs;
  if (update.outputs) axis.outputs = *update.outputs;
  if (update.preset) axis.preset = *update.preset;
  if (update.sample_time_s) axis.sample_time_s = *update.sample_time_s;
  axis.updated_at = updated_at;
}

StorageError history_conflict(Id axis_id, const std::vector<std::string>& dependents) {
  std::string list;
  for (std::size_t i = 0; i < dependents.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == dependents.size() ? " and " : ", ") + dependents[i];
  }
  return StorageError(StorageError::Kind::kConflict,
                      "axis " + std::to_string(axis_id) + " has " + list +
                          "; its preset, sample time and numbers of inputs and outputs are fixed once it has a history (create a new axis instead)");
}

}  // namespace fftune::storage
