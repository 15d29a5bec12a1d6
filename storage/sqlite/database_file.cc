#include "storage/sqlite/database_file.h"

#include <sqlite3.h>

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace fftune::storage::sqlite {

std::unique_ptr<Connection> open_database_file(const std::string& path, std::chrono::milliseconds busy_timeout) {
  if (path.empty()) throw std::invalid_argument("sqlite: the database path is empty");
  if (path == ":memory:" || path.starts_with("file::memory:")) {
    throw std::invalid_argument("sqlite: an in-memory database cannot be shared by a connection pool; give a file path");
  }
  if (sqlite3_threadsafe() == 0) {
    // The pool hands connections to different threads; a single-threaded libsqlite3 cannot allow that.
    throw StorageError(StorageError::Kind::kUnavailable, "sqlite: libsqlite3 was built without thread support");
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code error;
    std::filesystem::create_directories(parent, error);
    if (error) {
      throw StorageError(StorageError::Kind::kUnavailable,
                         "sqlite: cannot create the directory \"" + parent.string() + "\": " + error.message());
    }
  }
  auto connection = std::make_unique<Connection>(path, busy_timeout);
  connection->enable_wal();
  return connection;
}

}  // namespace fftune::storage::sqlite
