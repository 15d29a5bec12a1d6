#pragma once
/// @file
/// What the two SQL backends write differently, for the statements they share (storage/sql/):
/// placeholders ("?" in SQLite, "$1", "$2", … in PostgreSQL) and how an INSERT answers its new
/// id (sqlite3_last_insert_rowid, or "RETURNING id"). Connections, transactions, locking and the
/// lease clock stay with each backend.
#include <string>
#include <string_view>

namespace fftune::storage::sql {

enum class Dialect { kSqlite, kPostgres };

/// The default order of a list: newest first (both backends).
inline constexpr const char* kNewestFirst = "id DESC";

/// `statement` with its "?" placeholders as `dialect` writes them. The shared statements hold no
/// "?" other than placeholders (no string literal with one); a statement with one is refused.
/// @throws std::logic_error for a "?" inside a quoted literal.
std::string placeholders(std::string_view statement, Dialect dialect);

/// An INSERT … VALUES (…) that answers the new row's id in `dialect`: with " RETURNING id" for
/// PostgreSQL, as it is for SQLite (the caller reads last_insert_rowid()).
std::string insert_returning_id(std::string_view insert, Dialect dialect);

}  // namespace fftune::storage::sql
