#pragma once
/// @file
/// Strict, typed reading of JSON request bodies with the JSON path of every offending value in
/// the error (ApiError 400, field = path). NaN/Inf cannot arrive (not JSON; 1e400 overflows and
/// is rejected by the parser), nesting is limited, numbers must be finite and of the right kind.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <string>

namespace fftune::server {

using Json = nlohmann::json;

/// Limits on what a request may contain.
struct InputLimits {
  std::int64_t max_samples = 1'000'000;  ///< per signal channel
  int max_channels = 16;
  int max_model_order = 200;             ///< states / polynomial degree
};

/// What a JSON text will cost to parse into a Json (nlohmann's DOM), found by one pass over its
/// characters without building anything.
struct JsonShape {
  int max_depth = 0;                 ///< deepest nesting of arrays and objects
  std::size_t values = 0;            ///< every value (scalars, strings, arrays, objects)
  std::size_t containers = 0;        ///< arrays and objects
  std::size_t members = 0;           ///< object members (key: value pairs)
  std::size_t strings = 0;           ///< string values (not keys)
  std::size_t long_string_bytes = 0; ///< bytes of strings and keys longer than the 15 kept inline
  /// An upper bound of the DOM's heap (every allocation and its malloc header, vectors at
  /// their growth capacity), measured against glibc in json_util_test.
  std::size_t estimated_dom_bytes() const;
};

/// One pass over `text` (which need not be valid JSON: the parser says what is wrong).
JsonShape scan_json_shape(std::string_view text);

/// The most heap a request body may take once parsed: max(64 MiB, 6 × its size). Numbers as a
/// lab sends them ("1.234567e-06,") take about 3× their text; "[0,0,0,…]" or "[[],[],…]" take
/// up to 20× and are refused above it (a 64 MiB body of them would have taken 1.3 GB).
std::size_t max_parse_bytes(std::size_t body_bytes);

/// Parses a body that must be a JSON object. Nesting deeper than 64 levels is refused, and so is
/// a body whose DOM would exceed max_parse_bytes (ApiError 413), before anything is built.
/// @throws ApiError 400 for malformed JSON or a non-object.
Json parse_object(const std::string& body);

/// @throws ApiError 400 naming path.key for the first key of `object` that is not in `known`
///        ("unknown field; known: …"): an unknown field is an error, never a silent default.
void require_known_fields(const Json& object, std::initializer_list<const char*> known, const std::string& path);

/// "path.key" (or "key" when path is empty).
std::string join_path(const std::string& path, const std::string& key);

/// Field access, each @throws ApiError 400 naming path.key when missing (for required ones) or
/// of the wrong type / out of range.
const Json& require_field(const Json& object, const std::string& key, const std::string& path);
double require_number(const Json& object, const std::string& key, const std::string& path);
std::optional<double> optional_number(const Json& object, const std::string& key, const std::string& path);
double require_positive_number(const Json& object, const std::string& key, const std::string& path);
/// A sample time in seconds within fftune's range (core/common/checks.h: 1e-7 … 10 s).
double require_sample_time(const Json& object, const std::string& key, const std::string& path);
std::int64_t require_integer(const Json& object, const std::string& key, const std::string& path, std::int64_t min,
                             std::int64_t max);
std::optional<std::int64_t> optional_integer(const Json& object, const std::string& key, const std::string& path,
                                             std::int64_t min, std::int64_t max);
std::string require_string(const Json& object, const std::string& key, const std::string& path, std::size_t max_length = 200);
std::optional<std::string> optional_string(const Json& object, const std::string& key, const std::string& path,
                                           std::size_t max_length = 200);
std::optional<bool> optional_bool(const Json& object, const std::string& key, const std::string& path);

/// A JSON number that must be finite. @throws ApiError 400 naming path.
double as_number(const Json& value, const std::string& path);
/// [x0, x1, …] of finite numbers, at most max_length. @throws ApiError 400 naming path[i].
Eigen::VectorXd as_vector(const Json& value, const std::string& path, std::int64_t max_length);
/// [[row0…], [row1…], …] (rows of equal length). An empty array gives a 0 × 0 matrix.
Eigen::MatrixXd as_matrix(const Json& value, const std::string& path, std::int64_t max_rows, std::int64_t max_cols);
/// A signal in the API's layout: [x0, x1, …] for one channel or [[ch0…], [ch1…], …] per channel;
/// returns N × channels. @throws ApiError 400 for ragged channels, empty signals, limits.
Eigen::MatrixXd as_channels(const Json& value, const std::string& path, const InputLimits& limits);

/// The API's layout of an N × channels matrix: a flat array for one channel, else per channel.
Json channels_to_json(const Eigen::Ref<const Eigen::MatrixXd>& samples);
/// [x0, x1, …].
Json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v);

/// x, or null where it is not finite (NaN, ±inf): the "Real" of the job schemas.
Json number_or_null(double x);

/// Serializes with invalid UTF-8 replaced (never throws on user strings).
std::string dump(const Json& j);

}  // namespace fftune::server
