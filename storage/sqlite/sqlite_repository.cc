#include "storage/sqlite/sqlite_repository.h"

#include <set>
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

void require_unique_names(const std::vector<NamedSignal>& signals) {
  std::set<std::string> names;
  for (const NamedSignal& named : signals) {
    FFTUNE_CHECK_ARG(names.insert(named.name).second, "signals", "two signals are named \"" + named.name + "\"");
  }
}

}  // namespace fftune::storage::sqlite
