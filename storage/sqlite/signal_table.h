#pragma once
/// @file
/// Reading and writing the named signals of a record (tables reference_signals and
/// trial_signals: one row per signal with its owner, name, channels, length, sample time and
/// BLOB, see signal_blob.h). Internal to the SQLite backend.

#include <string>
#include <vector>

#include "storage/records.h"
#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

/// Which table holds the signals, and what owns them.
enum class SignalOwner {
  kReference,  ///< reference_signals.reference_id → references_.id
  kTrial,      ///< trial_signals.trial_id → trials.id
};

/// Inserts the signals of owner_id in order (they are read back in the same order). Must run
/// inside the caller's write transaction.
/// @throws StorageError(kConflict) for a duplicate name or a missing owner; other StorageErrors.
void insert_signals(Connection& connection, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals);

/// The signals of owner_id in insertion order.
/// @throws StorageError(kCorrupt) if a stored BLOB does not match its length and channel count, or
///         holds values a Signal rejects (non-finite samples, sample time ≤ 0).
std::vector<NamedSignal> load_signals(Connection& connection, SignalOwner owner, Id owner_id);

}  // namespace fftune::storage::sqlite
