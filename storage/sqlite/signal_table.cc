#include "storage/sqlite/signal_table.h"

#include <sqlite3.h>


#include "storage/common/signal_blob.h"

namespace fftune::storage::sqlite {

namespace {

// Every signal table has the columns (OWNER, KEY, channels, length, sample_time_s, data); the SQL is
// assembled from these constants only, values are bound.
constexpr const char* kShapeColumns = "channels, length, sample_time_s, data";

// Binds channels, length, sample_time_s and data to parameters first … first + 3. blob must stay
// alive until the statement is reset.
void bind_shape(Statement& statement, int first, const Signal& signal, const std::vector<unsigned char>& blob) {
  statement.bind_int64(first, signal.samples().cols());
  statement.bind_int64(first + 1, signal.samples().rows());
  statement.bind_double(first + 2, signal.sample_time_s());
  statement.bind_blob(first + 3, blob);
}

// Decodes channels, length, sample_time_s and data from columns first … first + 3.
// @throws StorageError(kCorrupt) prefixed with what.
Signal read_shape(const Statement& row, int first, const std::string& what) {
  if (row.column_type(first + 3) != SQLITE_BLOB) {
    throw StorageError(StorageError::Kind::kCorrupt, what + ": the data column does not hold a BLOB");
  }
  return decode_stored_signal(row.column_blob(first + 3), row.column_int64(first + 1), row.column_int64(first),
                              row.column_double(first + 2), what);
}

// Steps an INSERT whose key parameters are bound, binding the shape at parameter 3.
void run_insert(Statement& insert, const Signal& signal, const std::string& what) {
  const std::vector<unsigned char> blob = encode_signal_blob(signal.samples());
  bind_shape(insert, 3, signal, blob);
  try {
    insert.run();
  } catch (const StorageError& error) {
    throw StorageError(error.kind(), what + ": " + error.what());
  }
  insert.reset();  // blob dies at the end of this call
}

}  // namespace

void insert_signals(Connection& connection, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals) {
  const SignalTable& table = signal_table(owner);
  auto insert = connection.prepare(std::string("INSERT INTO ") + table.table + " (" + table.owner_column + ", name, " +
                                   kShapeColumns + ") VALUES (?, ?, ?, ?, ?, ?)");
  for (const NamedSignal& named : signals) {
    insert->bind_int64(1, owner_id);
    insert->bind_text(2, named.name);
    run_insert(*insert, named.signal, describe_signal(owner, owner_id, named.name));
  }
}

std::vector<NamedSignal> load_signals(Connection& connection, SignalOwner owner, Id owner_id) {
  // The names in insertion order first, then each BLOB through the (owner, name) index: one SELECT
  // of the BLOBs ORDER BY id had SQLite sort the rows, BLOBs and all, through a temporary file
  // (4 MB written and read back for a 10⁵-sample trial of five signals).
  std::vector<NamedSignal> signals;
  for (std::string& name : load_signal_names(connection, owner, owner_id)) {
    std::optional<Signal> signal = load_signal(connection, owner, owner_id, name);
    if (!signal) {  // the caller's transaction keeps the rows; a vanished one is a broken database
      throw StorageError(StorageError::Kind::kCorrupt, describe_signal(owner, owner_id, name) + ": listed but not found");
    }
    signals.push_back(NamedSignal{std::move(name), std::move(*signal)});
  }
  return signals;
}

std::vector<std::string> load_signal_names(Connection& connection, SignalOwner owner, Id owner_id) {
  const SignalTable& table = signal_table(owner);
  auto select = connection.prepare(std::string("SELECT name FROM ") + table.table + " WHERE " + table.owner_column +
                                   " = ? ORDER BY id");
  select->bind_int64(1, owner_id);
  std::vector<std::string> names;
  while (select->step()) names.push_back(select->column_text(0));
  return names;
}

std::optional<Signal> load_signal(Connection& connection, SignalOwner owner, Id owner_id, const std::string& name) {
  const SignalTable& table = signal_table(owner);
  auto select = connection.prepare(std::string("SELECT ") + kShapeColumns + " FROM " + table.table + " WHERE " +
                                   table.owner_column + " = ? AND name = ?");
  select->bind_int64(1, owner_id);
  select->bind_text(2, name);
  if (!select->step()) return std::nullopt;
  return read_shape(*select, 0, describe_signal(owner, owner_id, name));
}

void insert_ilc_signal(Connection& connection, Id session_id, int iteration, const Signal& signal) {
  auto insert = connection.prepare(std::string("INSERT INTO ilc_signals (session_id, iteration, ") + kShapeColumns +
                                   ") VALUES (?, ?, ?, ?, ?, ?)");
  insert->bind_int64(1, session_id);
  insert->bind_int64(2, iteration);
  run_insert(*insert, signal, describe_ilc_signal(session_id, iteration));
}

std::vector<IlcSignalRecord> load_ilc_signals(Connection& connection, Id session_id) {
  auto select = connection.prepare(std::string("SELECT iteration, ") + kShapeColumns +
                                   " FROM ilc_signals WHERE session_id = ? ORDER BY iteration");
  select->bind_int64(1, session_id);
  std::vector<IlcSignalRecord> signals;
  while (select->step()) {
    const int iteration = static_cast<int>(select->column_int64(0));
    signals.push_back(IlcSignalRecord{iteration, read_shape(*select, 1, describe_ilc_signal(session_id, iteration))});
  }
  return signals;
}

std::optional<Signal> load_ilc_signal(Connection& connection, Id session_id, int iteration) {
  auto select = connection.prepare(std::string("SELECT ") + kShapeColumns +
                                   " FROM ilc_signals WHERE session_id = ? AND iteration = ?");
  select->bind_int64(1, session_id);
  select->bind_int64(2, iteration);
  if (!select->step()) return std::nullopt;
  return read_shape(*select, 0, describe_ilc_signal(session_id, iteration));
}

}  // namespace fftune::storage::sqlite
