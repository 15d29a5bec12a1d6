#pragma once
/// @file
/// Reading and writing the stored signals of a record in PostgreSQL: one row per signal with its
/// owner, its key (a name, or an ILC iteration), channels, length, sample time and data (bytea in
/// the blob format of storage/common/signal_blob.h). The tables and columns are SQLite's
/// (storage/common/signal_owner.h). Internal to the PostgreSQL backend.

#include <optional>
#include <string>
#include <vector>

#include "storage/common/signal_owner.h"
#include "storage/postgresql/pg_repository_internal.h"

namespace fftune::storage::postgresql {

/// Inserts the signals of owner_id in order (read back in the same order), in the caller's write
/// transaction. @throws StorageError(kConflict) "OWNER N, signal "NAME": …" for a duplicate name or a
///         missing owner; other StorageErrors likewise prefixed.
void insert_signals(Transaction& transaction, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals);

/// The signals of owner_id in insertion order.
/// @throws StorageError(kCorrupt) if stored data does not match its length and channel count, or
///         holds values a Signal rejects.
std::vector<NamedSignal> load_signals(Transaction& transaction, SignalOwner owner, Id owner_id);

/// The names of owner_id's signals in insertion order (the data is not read).
std::vector<std::string> load_signal_names(Transaction& transaction, SignalOwner owner, Id owner_id);

/// One signal of owner_id by name, or nullopt. @throws StorageError(kCorrupt) as load_signals.
std::optional<Signal> load_signal(Transaction& transaction, SignalOwner owner, Id owner_id, const std::string& name);

/// Inserts the learned signal of one ILC iteration (ilc_signals), in the caller's transaction.
void insert_ilc_signal(Transaction& transaction, Id session_id, int iteration, const Signal& signal);

/// Every learned signal of a session, ascending by iteration. @throws StorageError(kCorrupt).
std::vector<IlcSignalRecord> load_ilc_signals(Transaction& transaction, Id session_id);

/// The learned signal of one ILC iteration, or nullopt. @throws StorageError(kCorrupt).
std::optional<Signal> load_ilc_signal(Transaction& transaction, Id session_id, int iteration);

}  // namespace fftune::storage::postgresql
