#pragma once
/// @file
/// Versioned schema migrations of the SQLite backend (docs/storage.md "Migrations").
///
/// The schema is an ordered list of SQL scripts numbered 1, 2, …; the table
/// `schema_migrations(version INTEGER PRIMARY KEY, applied_at TEXT)` records which ones a database
/// has. Opening a repository applies the missing ones in order, each in its own BEGIN IMMEDIATE
/// transaction together with its schema_migrations row, so a failing script leaves the database
/// at the previous version. Applied scripts are never edited: a change is a new script at the end.

#include <span>
#include <string>

#include "storage/clock.h"
#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

/// One schema step.
struct Migration {
  int version;              ///< 1, 2, … in order, no gaps
  const char* description;  ///< one line, for logs and docs
  const char* sql;          ///< constant DDL (may hold several statements)
};

/// The backend's migrations, oldest first.
std::span<const Migration> sqlite_migrations();

/// The version a fresh database reaches: sqlite_migrations().back().version.
int latest_sqlite_schema_version();

/// What apply_migrations() did.
struct MigrationResult {
  int from_version = 0;  ///< before (0 for a fresh database)
  int to_version = 0;    ///< after
};

/// The highest applied version recorded in schema_migrations (0 if the table is missing or empty).
int applied_schema_version(Connection& connection);

/// Creates schema_migrations if needed and applies, in order, every migration of `migrations`
/// whose version is not recorded yet, each in its own transaction (stamped applied_at = clock()).
/// Safe to run concurrently from several processes: a version applied meanwhile by another one is
/// skipped.
/// @throws std::invalid_argument if the versions are not 1, 2, … in order;
///         StorageError(kUnavailable) if the database is at a newer version than the list knows
///         (a newer fftuned migrated it); StorageError from SQLite if a script fails (its
///         transaction is rolled back; earlier migrations stay applied).
MigrationResult apply_migrations(Connection& connection, const Clock& clock,
                                 std::span<const Migration> migrations = sqlite_migrations());

/// Opens (creating it and its parent directories if needed) the SQLite database at path, enables
/// WAL and applies every pending migration. This is what `fftuned migrate --storage sqlite:PATH`
/// runs; opening a repository does the same.
/// @return the schema version after migrating (latest_sqlite_schema_version()).
/// @throws StorageError as Connection's constructor and apply_migrations().
int migrate_sqlite(const std::string& path);

}  // namespace fftune::storage::sqlite
