#pragma once
/// @file
/// Values in and out of PostgreSQL statements (libpqxx 6 passes parameters as text, bytea in binary
/// format). Internal to the PostgreSQL backend.
///
/// float8 travels as text: "%.17g" is exact for every finite binary64, and PostgreSQL 12+ prints
/// float8 in the shortest form that reads back to the same bits (extra_float_digits ≥ 1, the
/// default), parsed here with std::from_chars (locale-independent). ±Infinity and NaN use
/// PostgreSQL's spellings. Signals travel as bytea in binary format, bit for bit.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <pqxx/binarystring>
#include <pqxx/field>
#include <pqxx/strconv>

namespace fftune::storage::postgresql {

/// A text parameter that may be NULL (nullopt binds NULL).
using Nullable = std::optional<std::string>;

/// The text of a float8 parameter, exact (see the file comment).
std::string float8_text(double value);
/// nullopt → NULL.
Nullable nullable_int8(const std::optional<std::int64_t>& value);
Nullable nullable_float8(const std::optional<double>& value);
/// "" → NULL (timestamps and texts that are "" when absent).
Nullable nullable_text(const std::string& value);
/// A bytea parameter in binary format (copies the bytes).
pqxx::binarystring bytea(std::span<const unsigned char> bytes);

/// The field as text, "" for NULL.
std::string text(const pqxx::field& field);
/// @throws StorageError(kCorrupt) naming the column if NULL or not an integer.
std::int64_t int8(const pqxx::field& field);
/// nullopt for NULL. @throws StorageError(kCorrupt) if not an integer.
std::optional<std::int64_t> optional_int8(const pqxx::field& field);
/// @throws StorageError(kCorrupt) naming the column if NULL or not a number.
double float8(const pqxx::field& field);
std::optional<double> optional_float8(const pqxx::field& field);
/// PostgreSQL booleans read "t" / "f".
bool boolean(const pqxx::field& field);

/// The SQL expression that formats a timestamptz column as ISO 8601 UTC with milliseconds, as the
/// repository's clock writes its stamps: to_char(COLUMN AT TIME ZONE 'UTC', …).
std::string iso8601_utc(const std::string& column);

}  // namespace fftune::storage::postgresql

namespace pqxx {

/// Lets a Nullable be a statement parameter: nullopt is NULL, else its text.
template <>
struct string_traits<std::optional<std::string>> {
  static constexpr const char* name() noexcept { return "std::optional<std::string>"; }
  static constexpr bool has_null() noexcept { return true; }
  static bool is_null(const std::optional<std::string>& value) { return !value.has_value(); }
  static std::optional<std::string> null() { return std::nullopt; }
  static void from_string(const char text[], std::optional<std::string>& value) { value = std::string(text); }
  static std::string to_string(const std::optional<std::string>& value) { return value.value_or(std::string()); }
};

}  // namespace pqxx
