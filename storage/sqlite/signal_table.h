#pragma once
/// @file
/// Reading and writing the stored signals of a record: one row per signal with its owner, its key
/// (a name, or an ILC iteration), channels, length, sample time and BLOB (see signal_blob.h).
/// Tables: reference_signals, trial_signals, job_signals and controller_signals (keyed by name),
/// ilc_signals (keyed by iteration). All share one row layout and one codec. Internal to the SQLite backend.

#include <optional>
#include <string>
#include <vector>

#include "storage/common/signal_owner.h"
#include "storage/history.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

/// Inserts the signals of owner_id in order (they are read back in the same order). Must run
/// inside the caller's write transaction.
/// @throws StorageError(kConflict) for a duplicate name or a missing owner; other StorageErrors.
void insert_signals(Connection& connection, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals);

/// The signals of owner_id in insertion order.
/// @throws StorageError(kCorrupt) if a stored BLOB does not match its length and channel count, or
///         holds values a Signal rejects (non-finite samples, sample time ≤ 0).
std::vector<NamedSignal> load_signals(Connection& connection, SignalOwner owner, Id owner_id);

/// The names of owner_id's signals in insertion order (the BLOBs are not read).
std::vector<std::string> load_signal_names(Connection& connection, SignalOwner owner, Id owner_id);

/// One signal of owner_id by name, or nullopt. @throws StorageError(kCorrupt) as load_signals.
std::optional<Signal> load_signal(Connection& connection, SignalOwner owner, Id owner_id, const std::string& name);

/// Inserts the learned signal of one ILC iteration (table ilc_signals), inside the caller's write
/// transaction. @throws StorageError(kConflict) if the iteration already has one or the session is
///         missing.
void insert_ilc_signal(Connection& connection, Id session_id, int iteration, const Signal& signal);

/// Every learned signal of a session, ascending by iteration. @throws StorageError(kCorrupt) as
///         load_signals.
std::vector<IlcSignalRecord> load_ilc_signals(Connection& connection, Id session_id);

/// The learned signal of one ILC iteration, or nullopt. @throws StorageError(kCorrupt) as load_signals.
std::optional<Signal> load_ilc_signal(Connection& connection, Id session_id, int iteration);

}  // namespace fftune::storage::sqlite
