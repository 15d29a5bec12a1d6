#include "storage/sqlite/signal_table.h"

#include <sqlite3.h>

#include <stdexcept>

#include "storage/sqlite/signal_blob.h"

namespace fftune::storage::sqlite {

namespace {

// Constant SQL per table; only values are bound.
const std::string& insert_sql(SignalOwner owner) {
  static const std::string reference =
      "INSERT INTO reference_signals (reference_id, name, channels, length, sample_time_s, data) VALUES (?, ?, ?, ?, ?, ?)";
  static const std::string trial =
      "INSERT INTO trial_signals (trial_id, name, channels, length, sample_time_s, data) VALUES (?, ?, ?, ?, ?, ?)";
  return owner == SignalOwner::kReference ? reference : trial;
}

const std::string& select_sql(SignalOwner owner) {
  static const std::string reference =
      "SELECT name, channels, length, sample_time_s, data FROM reference_signals WHERE reference_id = ? ORDER BY id";
  static const std::string trial =
      "SELECT name, channels, length, sample_time_s, data FROM trial_signals WHERE trial_id = ? ORDER BY id";
  return owner == SignalOwner::kReference ? reference : trial;
}

std::string describe(SignalOwner owner, Id owner_id, const std::string& name) {
  return std::string(owner == SignalOwner::kReference ? "reference " : "trial ") + std::to_string(owner_id) +
         ", signal \"" + name + "\"";
}

}  // namespace

void insert_signals(Connection& connection, SignalOwner owner, Id owner_id, const std::vector<NamedSignal>& signals) {
  auto insert = connection.prepare(insert_sql(owner));
  for (const NamedSignal& named : signals) {
    const Eigen::MatrixXd& samples = named.signal.samples();
    const std::vector<unsigned char> blob = encode_signal_blob(samples);
    insert->bind_int64(1, owner_id);
    insert->bind_text(2, named.name);
    insert->bind_int64(3, samples.cols());
    insert->bind_int64(4, samples.rows());
    insert->bind_double(5, named.signal.sample_time_s());
    insert->bind_blob(6, blob);
    try {
      insert->run();
    } catch (const StorageError& error) {
      throw StorageError(error.kind(), describe(owner, owner_id, named.name) + ": " + error.what());
    }
    insert->reset();  // blob dies at the end of this iteration
  }
}

std::vector<NamedSignal> load_signals(Connection& connection, SignalOwner owner, Id owner_id) {
  auto select = connection.prepare(select_sql(owner));
  select->bind_int64(1, owner_id);
  std::vector<NamedSignal> signals;
  while (select->step()) {
    std::string name = select->column_text(0);
    const std::int64_t channels = select->column_int64(1);
    const std::int64_t length = select->column_int64(2);
    const double sample_time_s = select->column_double(3);
    try {
      if (select->column_type(4) != SQLITE_BLOB) {
        throw StorageError(StorageError::Kind::kCorrupt, "the data column does not hold a BLOB");
      }
      Eigen::MatrixXd samples = decode_signal_blob(select->column_blob(4), length, channels);
      signals.push_back(NamedSignal{name, Signal(std::move(samples), sample_time_s)});
    } catch (const StorageError& error) {
      throw StorageError(StorageError::Kind::kCorrupt, describe(owner, owner_id, name) + ": " + error.what());
    } catch (const std::invalid_argument& error) {  // fftune::InvalidArgument from Signal
      throw StorageError(StorageError::Kind::kCorrupt, describe(owner, owner_id, name) + ": " + error.what());
    }
  }
  return signals;
}

}  // namespace fftune::storage::sqlite
