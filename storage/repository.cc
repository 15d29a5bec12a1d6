#include "storage/repository.h"

#include <stdexcept>

#include "storage/postgresql/pg_url.h"
#include "storage/postgresql/pg_repository.h"
#include "storage/sqlite/sqlite_repository.h"

namespace fftune::storage {

std::unique_ptr<Repository> open_repository(const std::string& url) {
  constexpr std::string_view kSqlite = "sqlite:";
  if (url.starts_with(kSqlite)) {
    std::string path = url.substr(kSqlite.size());
    if (path.empty()) throw std::invalid_argument("storage URL \"" + url + "\" has no path; use sqlite:PATH");
    return std::make_unique<sqlite::SqliteRepository>(std::move(path));
  }
  if (url.starts_with("postgresql://") || url.starts_with("postgres://")) {
    return std::make_unique<postgresql::PostgresRepository>(url);
  }
  throw std::invalid_argument("unknown storage URL \"" + postgresql::redact_url(url) +
                              "\"; the known schemes are sqlite:PATH and postgresql://user@host:port/db");
}

}  // namespace fftune::storage
