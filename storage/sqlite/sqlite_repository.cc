#include "storage/sqlite/sqlite_repository.h"

#include <stdexcept>

#include "core/common/error.h"
#include "storage/sqlite/database_file.h"
#include "storage/sqlite/migrations.h"
#include "storage/sqlite/sqlite_repository_internal.h"

namespace fftune::storage::sqlite {

SqliteRepository::SqliteRepository(std::string path, SqliteOptions options)
    : path_(std::move(path)), clock_(options.clock ? std::move(options.clock) : Clock(system_clock_utc_iso8601)) {
  if (options.max_connections < 1) {
    throw std::invalid_argument("sqlite: max_connections must be >= 1, got " + std::to_string(options.max_connections));
  }
  std::unique_ptr<Connection> first = open_database_file(path_, options.busy_timeout);
  apply_migrations(*first, clock_);
  const std::chrono::milliseconds busy_timeout = options.busy_timeout;
  pool_ = std::make_unique<ConnectionPool>(
      [path = path_, busy_timeout] { return std::make_unique<Connection>(path, busy_timeout); },
      options.max_connections, busy_timeout, std::move(first));
}

SqliteRepository::~SqliteRepository() {
  try {
    ConnectionPool::Lease connection = pool_->borrow();
    connection->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const StorageError&) {
    // Best effort: another process may be reading; SQLite checkpoints again when the last
    // connection closes.
  }
}

int SqliteRepository::schema_version() {
  return read([](Connection& connection) { return applied_schema_version(connection); });
}

void require_step_fits_session(Connection& connection, const char* table, const char* what, Id session_id,
                               int expected_iteration, const NewTrial& trial) {
  auto select = connection.prepare(std::string("SELECT iteration, axis_id FROM ") + table + " WHERE id = ?");
  select->bind_int64(1, session_id);
  if (!select->step()) throw StorageError(StorageError::Kind::kConflict, missing_session_message(what, session_id));
  const std::int64_t iteration = select->column_int64(0);
  const Id axis_id = select->column_int64(1);
  if (iteration != expected_iteration) {  // another step got there first
    throw StorageError(StorageError::Kind::kConflict,
                       stale_iteration_message(what, session_id, iteration, expected_iteration));
  }
  FFTUNE_CHECK_ARG(trial.axis_id == axis_id, "trial.axis_id",
                   trial_on_other_axis_reason(trial.axis_id, what, session_id, axis_id));
}

bool update_session_status(Connection& connection, const char* table, Id session_id, const std::string& status,
                           const std::string& reason, const std::string& updated_at) {
  auto update = connection.prepare(std::string("UPDATE ") + table +
                                   " SET status = ?, status_reason = ?, updated_at = ? WHERE id = ?");
  update->bind_text(1, status);
  update->bind_text(2, reason);
  update->bind_text(3, updated_at);
  update->bind_int64(4, session_id);
  update->run();
  return connection.changes() > 0;
}

}  // namespace fftune::storage::sqlite
