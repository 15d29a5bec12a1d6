#include "storage/postgresql/pg_values.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "storage/repository.h"

namespace fftune::storage::postgresql {

namespace {

[[noreturn]] void corrupt(const pqxx::field& field, const std::string& what) {
  throw StorageError(StorageError::Kind::kCorrupt, std::string("postgresql: column ") + field.name() + " holds " +
                                                       (field.is_null() ? std::string("NULL") : "\"" + text(field) + "\"") +
                                                       ", not " + what);
}

}  // namespace

std::string float8_text(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

Nullable nullable_int8(const std::optional<std::int64_t>& value) {
  if (!value) return std::nullopt;
  return std::to_string(*value);
}

Nullable nullable_float8(const std::optional<double>& value) {
  if (!value) return std::nullopt;
  return float8_text(*value);
}

Nullable nullable_text(const std::string& value) {
  if (value.empty()) return std::nullopt;
  return value;
}

pqxx::binarystring bytea(std::span<const unsigned char> bytes) {
  // binarystring(const void*, size) copies; a zero-length bytea is '' (not NULL).
  static const unsigned char kNothing = 0;
  return pqxx::binarystring(bytes.empty() ? &kNothing : bytes.data(), bytes.size());
}

std::string text(const pqxx::field& field) {
  if (field.is_null()) return {};
  return std::string(field.c_str(), field.size());
}

std::int64_t int8(const pqxx::field& field) {
  if (field.is_null()) corrupt(field, "an integer");
  const char* begin = field.c_str();
  const char* end = begin + field.size();
  std::int64_t value = 0;
  const auto [stop, error] = std::from_chars(begin, end, value);
  if (error != std::errc() || stop != end) corrupt(field, "an integer");
  return value;
}

std::optional<std::int64_t> optional_int8(const pqxx::field& field) {
  if (field.is_null()) return std::nullopt;
  return int8(field);
}

double float8(const pqxx::field& field) {
  if (field.is_null()) corrupt(field, "a number");
  const char* begin = field.c_str();
  const char* end = begin + field.size();
  double value = 0.0;
  const auto [stop, error] = std::from_chars(begin, end, value);  // also "Infinity", "-Infinity", "NaN"
  if (error != std::errc() || stop != end) {
    // from_chars reports ERANGE for subnormal results on some libraries; strtod's value is exact there.
    if (error == std::errc::result_out_of_range && stop == end) return std::strtod(begin, nullptr);
    corrupt(field, "a number");
  }
  return value;
}

std::optional<double> optional_float8(const pqxx::field& field) {
  if (field.is_null()) return std::nullopt;
  return float8(field);
}

bool boolean(const pqxx::field& field) {
  const std::string value = text(field);
  if (value == "t") return true;
  if (value == "f") return false;
  corrupt(field, "a boolean");
}

std::string iso8601_utc(const std::string& column) {
  return "to_char(" + column + " AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";
}

}  // namespace fftune::storage::postgresql
