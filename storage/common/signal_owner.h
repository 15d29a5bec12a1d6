#pragma once
/// @file
/// Which table holds a record's signals, and how messages name a stored signal. The signal tables
/// have the same names and columns in every backend: OWNER_id, name (or iteration), channels,
/// length, sample_time_s, data. Internal to storage.

#include <string>

#include "storage/records.h"

namespace fftune::storage {

/// Which table holds the named signals, and what owns them.
enum class SignalOwner {
  kReference,   ///< reference_signals.reference_id → references_.id
  kTrial,       ///< trial_signals.trial_id → trials.id
  kJob,         ///< job_signals.job_id → jobs.id
  kController,  ///< controller_signals.controller_id → controllers.id
};

struct SignalTable {
  const char* table;         ///< "trial_signals"
  const char* owner_column;  ///< "trial_id"
  const char* label;         ///< "trial" (messages)
};

/// The table of owner's signals (constants: safe to paste into SQL).
const SignalTable& signal_table(SignalOwner owner) noexcept;

/// "trial 5, signal "e"": how errors name a named signal.
std::string describe_signal(SignalOwner owner, Id owner_id, const std::string& name);

/// "ILC session 3, signal of iteration 2".
std::string describe_ilc_signal(Id session_id, int iteration);

}  // namespace fftune::storage
