#include "server/json/json_util.h"

#include <algorithm>
#include <cmath>

#include "core/common/checks.h"
#include "core/common/format.h"
#include "server/http/problem.h"

namespace fftune::server {

std::size_t JsonShape::estimated_dom_bytes() const {
  // glibc malloc: 16 bytes of header and alignment per allocation. nlohmann::json is 16 bytes;
  // an array is a heap std::vector (24 + 16) whose storage grows to at most 2 × its size; an
  // object a heap std::map (48 + 16) with a node per member (32 links + 32 key + 16 value + 16);
  // a string value a heap std::string (32 + 16). Keys and strings past 15 bytes add their bytes
  // and a header.
  return 16 + 32 * values + 64 * containers + 96 * members + 48 * strings + long_string_bytes;
}

JsonShape scan_json_shape(std::string_view text) {
  JsonShape shape;
  int depth = 0;
  std::size_t i = 0;
  const std::size_t n = text.size();
  char previous = '\0';  // the last structural character, to tell keys from string values
  while (i < n) {
    const char c = text[i];
    if (c == '"') {
      std::size_t length = 0;
      ++i;
      while (i < n && text[i] != '"') {
        if (text[i] == '\\') ++i;
        ++i;
        ++length;
      }
      ++i;
      if (length > 15) shape.long_string_bytes += length + 17;
      // A key is followed by ':'; look past blanks.
      std::size_t k = i;
      while (k < n && (text[k] == ' ' || text[k] == '\n' || text[k] == '\r' || text[k] == '\t')) ++k;
      if (k < n && text[k] == ':') {
        ++shape.members;
      } else {
        ++shape.strings;
        ++shape.values;
      }
      previous = '"';
      continue;
    }
    switch (c) {
      case '[':
      case '{':
        ++depth;
        shape.max_depth = std::max(shape.max_depth, depth);
        ++shape.containers;
        ++shape.values;
        previous = c;
        break;
      case ']':
      case '}':
        --depth;
        previous = c;
        break;
      case ',':
      case ':':
        previous = c;
        break;
      case ' ':
      case '\n':
      case '\r':
      case '\t':
        break;
      default:
        // The first character of a number or literal (true, false, null) starts a value.
        if (previous == '[' || previous == ',' || previous == ':' || previous == '\0') {
          ++shape.values;
          previous = 'v';
        }
        break;
    }
    ++i;
  }
  return shape;
}

std::size_t max_parse_bytes(std::size_t body_bytes) { return std::max<std::size_t>(std::size_t{64} << 20, 6 * body_bytes); }

Json parse_object(const std::string& body) {
  constexpr int kMaxDepth = 64;
  const JsonShape shape = scan_json_shape(body);
  if (shape.max_depth > kMaxDepth) throw ApiError::bad_request("JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (shape.estimated_dom_bytes() > max_parse_bytes(body.size())) {
    throw ApiError(413, "Payload Too Large",
                   "the JSON body of " + std::to_string(body.size() >> 10) + " KiB holds " + std::to_string(shape.values) +
                       " values and would take about " + std::to_string(shape.estimated_dom_bytes() >> 20) + " MiB to parse (at most " +
                       std::to_string(max_parse_bytes(body.size()) >> 20) + " MiB)");
  }
  Json j;
  try {
    j = Json::parse(body, [](int depth, Json::parse_event_t, Json&) {
      if (depth > kMaxDepth) throw ApiError::bad_request("JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
      return true;
    });
  } catch (const Json::exception& e) {
    throw ApiError::bad_request(std::string("malformed JSON body: ") + e.what());
  }
  if (!j.is_object()) throw ApiError::bad_request("the request body must be a JSON object");
  return j;
}

void require_known_fields(const Json& object, std::initializer_list<const char*> known, const std::string& path) {
  if (!object.is_object()) return;
  for (const auto& [key, _] : object.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (ok) continue;
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw ApiError::bad_request("unknown field; known: " + list, join_path(path, key));
  }
}

std::string join_path(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

const Json& require_field(const Json& object, const std::string& key, const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) throw ApiError::bad_request("missing required field", join_path(path, key));
  return *it;
}

double as_number(const Json& value, const std::string& path) {
  if (!value.is_number()) throw ApiError::bad_request("must be a number, got " + std::string(value.type_name()), path);
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw ApiError::bad_request("must be finite", path);
  return x;
}

double require_number(const Json& object, const std::string& key, const std::string& path) {
  return as_number(require_field(object, key, path), join_path(path, key));
}

std::optional<double> optional_number(const Json& object, const std::string& key, const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  return as_number(*it, join_path(path, key));
}

double require_positive_number(const Json& object, const std::string& key, const std::string& path) {
  const double x = require_number(object, key, path);
  if (!(x > 0.0)) throw ApiError::bad_request("must be > 0, got " + format_number(x), join_path(path, key));
  return x;
}

double require_sample_time(const Json& object, const std::string& key, const std::string& path) {
  const double x = require_number(object, key, path);
  if (!(x >= kMinSampleTimeS && x <= kMaxSampleTimeS)) {
    throw ApiError::bad_request("must be a sample time between " + format_number(kMinSampleTimeS) + " s and " + format_number(kMaxSampleTimeS) +
                                    " s, got " + format_number(x),
                                join_path(path, key));
  }
  return x;
}

namespace {
std::int64_t integer_value(const Json& value, const std::string& path, std::int64_t min, std::int64_t max) {
  if (!value.is_number_integer() && !(value.is_number_float() && std::floor(value.get<double>()) == value.get<double>())) {
    throw ApiError::bad_request("must be an integer, got " + std::string(value.type_name()), path);
  }
  const double x = value.get<double>();
  if (x < static_cast<double>(min) || x > static_cast<double>(max)) {
    throw ApiError::bad_request("must be between " + std::to_string(min) + " and " + std::to_string(max), path);
  }
  return value.is_number_integer() ? value.get<std::int64_t>() : static_cast<std::int64_t>(x);
}
}  // namespace

std::int64_t require_integer(const Json& object, const std::string& key, const std::string& path, std::int64_t min,
                             std::int64_t max) {
  return integer_value(require_field(object, key, path), join_path(path, key), min, max);
}

std::optional<std::int64_t> optional_integer(const Json& object, const std::string& key, const std::string& path,
                                             std::int64_t min, std::int64_t max) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  return integer_value(*it, join_path(path, key), min, max);
}

std::string require_string(const Json& object, const std::string& key, const std::string& path, std::size_t max_length) {
  const Json& v = require_field(object, key, path);
  if (!v.is_string()) throw ApiError::bad_request("must be a string, got " + std::string(v.type_name()), join_path(path, key));
  std::string s = v.get<std::string>();
  if (s.empty()) throw ApiError::bad_request("must not be empty", join_path(path, key));
  if (s.size() > max_length) {
    throw ApiError::bad_request("longer than " + std::to_string(max_length) + " characters", join_path(path, key));
  }
  return s;
}

std::optional<std::string> optional_string(const Json& object, const std::string& key, const std::string& path,
                                           std::size_t max_length) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  return require_string(object, key, path, max_length);
}

std::optional<bool> optional_bool(const Json& object, const std::string& key, const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  if (!it->is_boolean()) throw ApiError::bad_request("must be true or false", join_path(path, key));
  return it->get<bool>();
}

Eigen::VectorXd as_vector(const Json& value, const std::string& path, std::int64_t max_length) {
  if (!value.is_array()) throw ApiError::bad_request("must be an array of numbers, got " + std::string(value.type_name()), path);
  if (static_cast<std::int64_t>(value.size()) > max_length) {
    throw ApiError::bad_request("has " + std::to_string(value.size()) + " entries; the limit is " + std::to_string(max_length), path);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i) v(static_cast<Eigen::Index>(i)) = as_number(value[i], path + "[" + std::to_string(i) + "]");
  return v;
}

Eigen::MatrixXd as_matrix(const Json& value, const std::string& path, std::int64_t max_rows, std::int64_t max_cols) {
  if (!value.is_array()) throw ApiError::bad_request("must be an array of rows, got " + std::string(value.type_name()), path);
  if (value.empty()) return Eigen::MatrixXd(0, 0);
  if (static_cast<std::int64_t>(value.size()) > max_rows) {
    throw ApiError::bad_request("has more than " + std::to_string(max_rows) + " rows", path);
  }
  const std::string row0 = path + "[0]";
  if (!value[0].is_array()) throw ApiError::bad_request("each row must be an array of numbers", row0);
  const std::size_t cols = value[0].size();
  Eigen::MatrixXd M(static_cast<Eigen::Index>(value.size()), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string rp = path + "[" + std::to_string(i) + "]";
    const Eigen::VectorXd row = as_vector(value[i], rp, max_cols);
    if (static_cast<std::size_t>(row.size()) != cols) {
      throw ApiError::bad_request("has " + std::to_string(row.size()) + " entries but row 0 has " + std::to_string(cols), rp);
    }
    // Rows of no entries: nothing to copy (and M.row(i) of an n × 0 matrix would offset a null
    // pointer, found by fuzz_model_json under UBSan).
    if (cols > 0) M.row(static_cast<Eigen::Index>(i)) = row.transpose();
  }
  return M;
}

Eigen::MatrixXd as_channels(const Json& value, const std::string& path, const InputLimits& limits) {
  if (!value.is_array() || value.empty()) throw ApiError::bad_request("must be a non-empty array (or an array per channel)", path);
  if (!value[0].is_array()) {
    const Eigen::VectorXd v = as_vector(value, path, limits.max_samples);
    return v;
  }
  if (static_cast<int>(value.size()) > limits.max_channels) {
    throw ApiError::bad_request("has " + std::to_string(value.size()) + " channels; the limit is " + std::to_string(limits.max_channels), path);
  }
  const std::size_t n = value[0].size();
  if (n == 0) throw ApiError::bad_request("channel 0 is empty", path + "[0]");
  Eigen::MatrixXd M(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(value.size()));
  for (std::size_t c = 0; c < value.size(); ++c) {
    const std::string cp = path + "[" + std::to_string(c) + "]";
    const Eigen::VectorXd v = as_vector(value[c], cp, limits.max_samples);
    if (static_cast<std::size_t>(v.size()) != n) {
      throw ApiError::bad_request("has " + std::to_string(v.size()) + " samples but channel 0 has " + std::to_string(n), cp);
    }
    M.col(static_cast<Eigen::Index>(c)) = v;
  }
  return M;
}

Json channels_to_json(const Eigen::Ref<const Eigen::MatrixXd>& samples) {
  auto column = [&](Eigen::Index c) {
    Json a = Json::array();
    const auto col = samples.col(c);
    for (Eigen::Index k = 0; k < samples.rows(); ++k) a.push_back(col(k));
    return a;
  };
  if (samples.cols() == 1) return column(0);
  Json out = Json::array();
  for (Eigen::Index c = 0; c < samples.cols(); ++c) out.push_back(column(c));
  return out;
}

Json number_or_null(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

Json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace fftune::server
