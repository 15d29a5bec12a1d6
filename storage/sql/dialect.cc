#include "storage/sql/dialect.h"

#include <stdexcept>

namespace fftune::storage::sql {

std::string placeholders(std::string_view statement, Dialect dialect) {
  std::string out;
  out.reserve(statement.size() + 16);
  int n = 0;
  bool quoted = false;
  for (char c : statement) {
    if (c == '\'') quoted = !quoted;
    if (c == '?') {
      if (quoted) throw std::logic_error("a shared statement holds a '?' inside a literal: " + std::string(statement));
      ++n;
      if (dialect == Dialect::kPostgres) {
        out += '$';
        out += std::to_string(n);
        continue;
      }
    }
    out += c;
  }
  return out;
}

std::string insert_returning_id(std::string_view insert, Dialect dialect) {
  std::string out = placeholders(insert, dialect);
  if (dialect == Dialect::kPostgres) out += " RETURNING id";
  return out;
}

}  // namespace fftune::storage::sql
