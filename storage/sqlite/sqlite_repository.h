#pragma once
/// @file
/// The SQLite backend of the Repository (the default storage, URL "sqlite:PATH"). The schema, the
/// blob format and the migration procedure are in docs/storage.md.
///
/// Concurrency model:
///  - a ConnectionPool (connection_pool.h) gives each calling thread a sqlite3* connection of its
///    own for the duration of one method (a mutex-protected free list; new connections are opened
///    on demand up to SqliteOptions::max_connections, then callers wait for a returned one);
///  - the database runs in WAL mode, so reads (each in one read transaction: a list's page and
///    its total come from the same snapshot) run concurrently with each other and with a write;
///  - every write is one BEGIN IMMEDIATE … COMMIT transaction, rolled back on any exception.
///    Writers of this process queue on a mutex before BEGIN IMMEDIATE (so they do not spin in
///    SQLite's busy handler against each other); writers of other processes (`fftuned migrate`,
///    `fftuned token create`) are waited for up to the busy timeout, then kUnavailable.
/// Every public method is thread-safe. The destructor must not run concurrently with any of them.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "storage/repository.h"
#include "storage/sqlite/clock.h"

namespace fftune::storage::sqlite {

class Connection;
class ConnectionPool;

/// Settings of a SqliteRepository; the defaults are what open_repository() uses.
struct SqliteOptions {
  /// Source of created_at / updated_at; empty means system_clock_utc_iso8601. Must be thread-safe.
  Clock clock;
  /// Upper bound of open connections (≥ 1); one per concurrently calling thread is ideal.
  int max_connections = 16;
  /// How long to wait for a lock (another process's write) or a free connection → kUnavailable.
  std::chrono::milliseconds busy_timeout{5000};
};

/// A Repository on one SQLite database file.
class SqliteRepository final : public Repository {
 public:
  /// Opens (creating it and its parent directories) the database at path, switches it to WAL and
  /// applies the pending migrations (migrations.h).
  /// @throws std::invalid_argument for an empty path, ":memory:" or max_connections < 1;
  ///         StorageError(kUnavailable) if it cannot be opened or its schema is newer than this
  ///         build knows; StorageError(kCorrupt) if the file is not an SQLite database.
  explicit SqliteRepository(std::string path, SqliteOptions options = {});
  /// Checkpoints the WAL into the database file (PRAGMA wal_checkpoint(TRUNCATE), best effort),
  /// then finalizes every statement and closes every connection.
  ~SqliteRepository() override;
  SqliteRepository(const SqliteRepository&) = delete;
  SqliteRepository& operator=(const SqliteRepository&) = delete;

  /// The database file's path as given.
  const std::string& path() const noexcept { return path_; }

  std::string backend() const override { return "sqlite"; }
  int schema_version() override;

  /// Stamps created_at = updated_at = clock().
  AxisRecord create_axis(const NewAxis& axis) override;
  std::optional<AxisRecord> get_axis(Id id) override;
  /// Filters name and preset are exact matches. limit is clamped to 1 … 1000, offset to ≥ 0.
  Page<AxisRecord> list_axes(const AxisQuery& query) override;
  /// Sets updated_at = clock() when at least one field is set; an update with no field set
  /// returns the record unchanged and writes nothing.
  std::optional<AxisRecord> update_axis(Id id, const AxisUpdate& update) override;
  /// With cascade, deletes the axis's trials and their signals in the same transaction.
  DeleteOutcome delete_axis(Id id, bool cascade) override;

  /// The record's length and channels are those of its signals (0 and 0 without signals).
  /// @throws fftune::InvalidArgument("signals") if the signals differ in length or channel count,
  ///         or two share a name.
  ReferenceRecord create_reference(const NewReference& reference) override;
  std::optional<ReferenceRecord> get_reference(Id id, bool with_signals) override;
  /// Filter kind is an exact match; limit and offset as list_axes.
  Page<ReferenceRecord> list_references(const ReferenceQuery& query) override;

  /// @throws StorageError(kConflict) naming the missing id if the axis or the reference does not
  ///         exist (nothing is written); fftune::InvalidArgument("signals") if a signal's length
  ///         differs from trial.length or two signals share a name.
  TrialRecord create_trial(const NewTrial& trial) override;
  std::optional<TrialRecord> get_trial(Id id, bool with_signals) override;
  /// Filters axis_id, reference_id and source are exact matches; limit and offset as list_axes.
  Page<TrialRecord> list_trials(const TrialQuery& query) override;

 private:
  /// Runs body(connection) in a write transaction on a borrowed connection; commits if it
  /// returns, rolls back if it throws.
  template <typename Body>
  auto write(Body&& body);
  /// Runs body(connection) in a read transaction on a borrowed connection.
  template <typename Body>
  auto read(Body&& body);

  std::string path_;
  Clock clock_;
  std::unique_ptr<ConnectionPool> pool_;
  std::mutex write_mutex_;  // serializes this process's write transactions
};

}  // namespace fftune::storage::sqlite
