#pragma once
/// @file
/// Opening the database file of the SQLite backend: path checks, parent directories, WAL.
/// Internal to the SQLite backend.

#include <chrono>
#include <memory>
#include <string>

#include "storage/sqlite/connection.h"

namespace fftune::storage::sqlite {

/// How long a connection waits for a lock held by another connection or process before an
/// operation fails with StorageError(kUnavailable).
inline constexpr std::chrono::milliseconds kDefaultBusyTimeout{5000};

/// Opens the first connection to the database file at path: creates the parent directories,
/// opens (creating) the file and switches it to WAL journaling.
/// @throws std::invalid_argument for an empty path or an in-memory database (":memory:", which a
///         pool of connections cannot share); StorageError(kUnavailable) if the directories cannot
///         be created or the file cannot be opened; StorageError(kCorrupt) if it is not a database.
std::unique_ptr<Connection> open_database_file(const std::string& path, std::chrono::milliseconds busy_timeout);

}  // namespace fftune::storage::sqlite
