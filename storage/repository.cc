#include "storage/repository.h"

#include <stdexcept>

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
    throw std::invalid_argument("storage URL \"" + url +
                                "\": the PostgreSQL backend is not available yet; the known scheme is sqlite:PATH");
  }
  throw std::invalid_argument("unknown storage URL \"" + url +
                              "\"; the known scheme is sqlite:PATH (postgresql://user@host:port/db comes later)");
}

}  // namespace fftune::storage
