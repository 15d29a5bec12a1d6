#pragma once
/// @file
/// Versioned schema migrations of the PostgreSQL backend (docs/storage.md "PostgreSQL backend").
///
/// The same procedure and the same version numbers as the SQLite backend's (sqlite/migrations.h):
/// version N holds the same tables, columns and constraints in both, in each one's dialect. The
/// table schema_migrations(version, applied_at) of the connection's current schema records what a
/// database has; opening a repository applies the missing ones in order, each in its own
/// transaction together with its row. Daemons that start at the same time do not race: every
/// migration transaction first takes a transaction-scoped advisory lock (pg_advisory_xact_lock),
/// then skips a version another daemon applied meanwhile.

#include <span>
#include <string>

#include "storage/clock.h"
#include "storage/postgresql/pg_connection.h"

namespace fftune::storage::postgresql {

/// One schema step.
struct Migration {
  int version;              ///< 1, 2, … in order, no gaps
  const char* description;  ///< one line, for logs and docs
  const char* sql;          ///< constant DDL (may hold several statements)
};

/// The backend's migrations, oldest first.
std::span<const Migration> postgresql_migrations();

/// The version a fresh database reaches: postgresql_migrations().back().version.
int latest_postgresql_schema_version();

/// The highest applied version in the current schema's schema_migrations (0 if the table is
/// missing or empty).
int applied_schema_version(Connection& connection);

/// What apply_migrations() did.
struct MigrationResult {
  int from_version = 0;
  int to_version = 0;
};

/// Creates schema_migrations if needed and applies every migration of `migrations` that is not
/// recorded yet, each in its own transaction under the advisory lock (stamped applied_at =
/// clock()).
/// @throws std::invalid_argument if the versions are not 1, 2, … in order;
///         StorageError(kUnavailable) if the database is at a newer version than the list knows
///         (upgrade fftuned); the StorageError of a failing script (its transaction is rolled back,
///         earlier migrations stay applied).
MigrationResult apply_migrations(Connection& connection, const Clock& clock,
                                 std::span<const Migration> migrations = postgresql_migrations());

/// Connects to url and applies every pending migration: what `fftuned migrate --storage
/// postgresql://…` runs; opening a repository does the same.
/// @return the schema version after migrating. @throws StorageError as Connection and apply_migrations().
int migrate_postgresql(const std::string& url);

}  // namespace fftune::storage::postgresql
