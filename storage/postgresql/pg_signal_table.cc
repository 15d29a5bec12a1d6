#include "storage/postgresql/pg_signal_table.h"

#include "storage/common/signal_blob.h"

namespace fftune::storage::postgresql {

namespace {

constexpr const char* kShapeColumns = "channels, length, sample_time_s, data";

// Decodes channels, length, sample_time_s and data from columns first … first + 3.
Signal read_shape(const pqxx::row& row, int first, const std::string& what) {
  const pqxx::binarystring data(row[first + 3]);
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  return decode_stored_signal(std::span<const unsigned char>(bytes, data.size()), int8(row[first + 1]),
                              int8(row[first]), float8(row[first + 2]), what);
}

// Runs an INSERT of one signal whose first two parameters (owner, key) are given.
template <typename Key>
void insert_one(Transaction& transaction, const std::string& sql, Id owner_id, const Key& key, const Signal& signal,
                const std::string& what) {
  const std::vector<unsigned char> blob = encode_signal_blob(signal.samples());
  try {
    transaction.exec_params(sql, owner_id, key, static_cast<std::int64_t>(signal.samples().cols()),
                            static_cast<std::int64_t>(signal.samples().rows()), float8_text(signal.sample_time_s()),
                            bytea(blob));
  } catch (...) {
    rethrow_with_context(what);
  }
}

}  // namespace

void insert_signals(Transaction& transaction, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals) {
  const SignalTable& table = signal_table(owner);
  const std::string sql = std::string("INSERT INTO ") + table.table + " (" + table.owner_column + ", name, " +
                          kShapeColumns + ") VALUES ($1, $2, $3, $4, $5, $6)";
  for (const NamedSignal& named : signals) {
    insert_one(transaction, sql, owner_id, named.name, named.signal, describe_signal(owner, owner_id, named.name));
  }
}

std::vector<NamedSignal> load_signals(Transaction& transaction, SignalOwner owner, Id owner_id) {
  const SignalTable& table = signal_table(owner);
  const pqxx::result rows = transaction.exec_params(std::string("SELECT name, ") + kShapeColumns + " FROM " +
                                                        table.table + " WHERE " + table.owner_column +
                                                        " = $1 ORDER BY id",
                                                    owner_id);
  std::vector<NamedSignal> signals;
  signals.reserve(rows.size());
  for (const pqxx::row& row : rows) {
    std::string name = text(row[0]);
    Signal signal = read_shape(row, 1, describe_signal(owner, owner_id, name));
    signals.push_back(NamedSignal{std::move(name), std::move(signal)});
  }
  return signals;
}

std::vector<std::string> load_signal_names(Transaction& transaction, SignalOwner owner, Id owner_id) {
  const SignalTable& table = signal_table(owner);
  std::vector<std::string> names;
  for (const pqxx::row& row : transaction.exec_params(std::string("SELECT name FROM ") + table.table + " WHERE " +
                                                          table.owner_column + " = $1 ORDER BY id",
                                                      owner_id)) {
    names.push_back(text(row[0]));
  }
  return names;
}

std::optional<Signal> load_signal(Transaction& transaction, SignalOwner owner, Id owner_id, const std::string& name) {
  const SignalTable& table = signal_table(owner);
  const pqxx::result rows = transaction.exec_params(std::string("SELECT ") + kShapeColumns + " FROM " + table.table +
                                                        " WHERE " + table.owner_column + " = $1 AND name = $2",
                                                    owner_id, name);
  if (rows.empty()) return std::nullopt;
  return read_shape(rows[0], 0, describe_signal(owner, owner_id, name));
}

void insert_ilc_signal(Transaction& transaction, Id session_id, int iteration, const Signal& signal) {
  insert_one(transaction,
             std::string("INSERT INTO ilc_signals (session_id, iteration, ") + kShapeColumns +
                 ") VALUES ($1, $2, $3, $4, $5, $6)",
             session_id, iteration, signal, describe_ilc_signal(session_id, iteration));
}

std::vector<IlcSignalRecord> load_ilc_signals(Transaction& transaction, Id session_id) {
  const pqxx::result rows = transaction.exec_params(
      std::string("SELECT iteration, ") + kShapeColumns + " FROM ilc_signals WHERE session_id = $1 ORDER BY iteration",
      session_id);
  std::vector<IlcSignalRecord> signals;
  signals.reserve(rows.size());
  for (const pqxx::row& row : rows) {
    const int iteration = static_cast<int>(int8(row[0]));
    signals.push_back(IlcSignalRecord{iteration, read_shape(row, 1, describe_ilc_signal(session_id, iteration))});
  }
  return signals;
}

std::optional<Signal> load_ilc_signal(Transaction& transaction, Id session_id, int iteration) {
  const pqxx::result rows = transaction.exec_params(
      std::string("SELECT ") + kShapeColumns + " FROM ilc_signals WHERE session_id = $1 AND iteration = $2",
      session_id, iteration);
  if (rows.empty()) return std::nullopt;
  return read_shape(rows[0], 0, describe_ilc_signal(session_id, iteration));
}

}  // namespace fftune::storage::postgresql
