#include "server/json/trial_upload_reader.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <string_view>
#include <vector>

#include "server/http/problem.h"
#include "server/json/trial_json.h"

namespace fftune::server {
namespace {

/// A cursor over the body. Every read_* returns false where the reader gives up; the caller
/// then hands the whole body to the DOM route, so none of them needs to say why.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : p_(text.data()), begin_(text.data()), end_(text.data() + text.size()) {}

  std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  bool at_end() const { return p_ == end_; }

  /// JSON whitespace: space, tab, line feed, carriage return.
  void skip_ws() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  bool consume(char c) {
    if (p_ == end_ || *p_ != c) return false;
    ++p_;
    return true;
  }
  bool peek(char c) const { return p_ != end_ && *p_ == c; }

  /// A string of printable ASCII without escapes (every key the reader itself interprets).
  bool read_plain_string(std::string_view& out) {
    if (!consume('"')) return false;
    const char* start = p_;
    while (p_ != end_ && *p_ != '"') {
      const auto c = static_cast<unsigned char>(*p_);
      if (c < 0x20 || c >= 0x7F || c == '\\') return false;
      ++p_;
    }
    if (p_ == end_) return false;
    out = std::string_view(start, static_cast<std::size_t>(p_ - start));
    ++p_;
    return true;
  }

  /// Moves past one JSON value without checking it: nlohmann checks it afterwards, as part of
  /// the rest of the body. What must be exact is where the value ends, i.e. where strings end
  /// (at the first quote that no backslash escapes) and brackets close.
  bool skip_value() {
    int depth = 0;
    do {
      skip_ws();
      if (p_ == end_) return false;
      const char c = *p_;
      if (c == '"') {
        ++p_;
        while (p_ != end_ && *p_ != '"') {
          if (*p_ == '\\' && ++p_ == end_) return false;  // a backslash escapes the next character
          ++p_;
        }
        if (p_ == end_) return false;
        ++p_;
      } else if (c == '{' || c == '[') {
        ++depth;
        ++p_;
      } else if (c == '}' || c == ']') {
        if (--depth < 0) return false;
        ++p_;
      } else {
        // numbers, literals, separators: anything up to the next structural character or quote
        while (p_ != end_ && *p_ != '"' && *p_ != '{' && *p_ != '[' && *p_ != '}' && *p_ != ']' && *p_ != ',') ++p_;
        if (depth == 0) break;
        if (p_ != end_ && *p_ == ',') ++p_;
      }
    } while (depth > 0);
    return true;
  }

  /// A number in JSON's grammar, -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?, as nlohmann
  /// reads it: a finite double, correctly rounded (strtod there, from_chars here); an integer
  /// token as the integer converted to double — the same value, except that "-0" is the
  /// integer 0, i.e. +0.0. Out of the double range (1e400, and values from_chars reports as
  /// underflowing): false. from_chars reads a superset of that grammar, so what it takes is
  /// checked afterwards: no '+', '.', "inf" or "nan" first, no leading zero, digits after a
  /// point (a missing exponent's digits end the number, and the caller then finds no
  /// delimiter).
  bool read_number(double& out) {
    const char* start = p_;
    const char* digits = p_ != end_ && *p_ == '-' ? p_ + 1 : p_;
    if (digits == end_ || !is_digit(*digits)) return false;
    const auto [stop, ec] = std::from_chars(start, end_, out);
    if (ec != std::errc()) return false;
    if (*digits == '0' && digits + 1 != stop && is_digit(digits[1])) return false;
    const char* point = static_cast<const char*>(std::memchr(digits, '.', static_cast<std::size_t>(stop - digits)));
    if (point != nullptr && (point + 1 == stop || !is_digit(point[1]))) return false;
    if (out == 0.0 && point == nullptr && std::find_if(digits, stop, [](char c) { return c == 'e' || c == 'E'; }) == stop) out = 0.0;
    p_ = stop;
    return true;
  }

 private:
  static bool is_digit(char c) { return c >= '0' && c <= '9'; }

  const char* p_;
  const char* begin_;
  const char* end_;
};

/// A signal longer than the sample limit: refused with as_vector's words, without building the
/// DOM for them (a 200 MB upload took 4.4 GB and 19 s to be refused).
struct TooLong {
  std::int64_t entries;
  std::int64_t limit;
  int channel = -1;  ///< the channel of a per-channel signal, −1 for a flat one
};

/// Counts the rest of a number array past the limit (the scanner stands after a ','), without
/// storing it. @throws TooLong with the count; false if the array is not one of numbers.
bool count_past_limit(Scanner& s, std::int64_t read, std::int64_t max_length) {
  std::int64_t entries = read;
  for (;;) {
    double x = 0.0;
    if (!s.read_number(x)) return false;
    ++entries;
    s.skip_ws();
    if (s.consume(']')) throw TooLong{entries, max_length};
    if (!s.consume(',')) return false;
    s.skip_ws();
  }
}

/// [x, …] of numbers into `out`, at most `max_length` of them; the scanner stands on '['.
/// @throws TooLong past max_length.
bool read_number_array(Scanner& s, std::vector<double>& out, std::int64_t max_length) {
  if (!s.consume('[')) return false;
  s.skip_ws();
  if (s.consume(']')) return true;
  for (;;) {
    if (static_cast<std::int64_t>(out.size()) >= max_length) return count_past_limit(s, static_cast<std::int64_t>(out.size()), max_length);
    double x = 0.0;
    if (!s.read_number(x)) return false;
    out.push_back(x);
    s.skip_ws();
    if (s.consume(']')) return true;
    if (!s.consume(',')) return false;
    s.skip_ws();
  }
}

/// One signal, [x0, x1, …] or [[ch0…], [ch1…], …], as as_channels returns it; false for every
/// value as_channels refuses (those go the DOM route for its message) and every value the
/// reader does not handle. `expected_length`: a guess for the buffers (the previous signal's).
bool read_signal(Scanner& s, const InputLimits& limits, std::size_t expected_length, Eigen::MatrixXd& out) {
  Scanner inside = s;
  if (!inside.consume('[')) return false;
  inside.skip_ws();
  if (!inside.peek('[')) {
    std::vector<double> values;
    values.reserve(expected_length);
    if (!read_number_array(s, values, limits.max_samples) || values.empty()) return false;
    out = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
    return true;
  }
  s = inside;
  std::vector<std::vector<double>> channels;
  for (;;) {
    if (static_cast<int>(channels.size()) >= limits.max_channels) return false;
    channels.emplace_back();
    channels.back().reserve(channels.size() > 1 ? channels.front().size() : expected_length);
    try {
      if (!read_number_array(s, channels.back(), limits.max_samples)) return false;
    } catch (TooLong& e) {
      e.channel = static_cast<int>(channels.size()) - 1;
      throw;
    }
    if (channels.back().empty() || channels.back().size() != channels.front().size()) return false;
    s.skip_ws();
    if (s.consume(']')) break;
    if (!s.consume(',')) return false;
    s.skip_ws();
  }
  const auto n = static_cast<Eigen::Index>(channels.front().size());
  out.resize(n, static_cast<Eigen::Index>(channels.size()));
  for (std::size_t c = 0; c < channels.size(); ++c) {
    out.col(static_cast<Eigen::Index>(c)) = Eigen::Map<const Eigen::VectorXd>(channels[c].data(), n);
  }
  return true;
}

/// The "signals" object; the scanner stands on its '{'.
bool read_signals(Scanner& s, const InputLimits& limits, std::map<std::string, Eigen::MatrixXd>& signals) {
  const std::vector<std::string>& known = trial_signal_names();
  std::size_t expected_length = 1024;
  if (!s.consume('{')) return false;
  s.skip_ws();
  if (s.consume('}')) return true;
  for (;;) {
    std::string_view name;
    if (!s.read_plain_string(name)) return false;
    if (std::find(known.begin(), known.end(), name) == known.end()) return false;
    std::string key(name);
    if (signals.count(key)) return false;  // a repeated name: the DOM keeps the last one
    s.skip_ws();
    if (!s.consume(':')) return false;
    s.skip_ws();
    Eigen::MatrixXd& signal = signals[key];
    try {
      if (!read_signal(s, limits, expected_length, signal)) return false;
    } catch (const TooLong& e) {
      // as_vector's words and path (json_util.cc), as the DOM route would refuse it.
      throw ApiError::bad_request("has " + std::to_string(e.entries) + " entries; the limit is " + std::to_string(e.limit),
                                  "signals." + key + (e.channel >= 0 ? "[" + std::to_string(e.channel) + "]" : ""));
    }
    expected_length = static_cast<std::size_t>(signal.rows());
    s.skip_ws();
    if (s.consume('}')) return true;
    if (!s.consume(',')) return false;
    s.skip_ws();
  }
}

std::optional<TrialUploadBody> read_fast(const std::string& body, const InputLimits& limits) {
  Scanner s(body);
  s.skip_ws();
  if (!s.consume('{')) return std::nullopt;
  std::size_t signals_begin = 0, signals_end = 0;
  std::map<std::string, Eigen::MatrixXd> signals;
  bool have_signals = false;
  s.skip_ws();
  if (s.peek('}')) return std::nullopt;
  for (;;) {
    // Keys other than "signals" may hold escapes; those are skipped as strings and checked by
    // nlohmann with the rest. A key spelt with escapes that means "signals" leaves the real
    // signals in the rest, where the check below finds them.
    std::string_view key;
    Scanner at_key = s;
    const bool plain = at_key.read_plain_string(key);
    if (plain && key == "signals") {
      if (have_signals) return std::nullopt;
      s = at_key;
      s.skip_ws();
      if (!s.consume(':')) return std::nullopt;
      s.skip_ws();
      if (!s.peek('{')) return std::nullopt;
      signals_begin = s.offset();
      if (!read_signals(s, limits, signals)) return std::nullopt;
      signals_end = s.offset();
      have_signals = true;
    } else {
      if (!s.peek('"') || !s.skip_value()) return std::nullopt;
      s.skip_ws();
      if (!s.consume(':')) return std::nullopt;
      if (!s.skip_value()) return std::nullopt;
    }
    s.skip_ws();
    if (s.consume('}')) break;
    if (!s.consume(',')) return std::nullopt;
    s.skip_ws();
  }
  s.skip_ws();
  if (!s.at_end() || !have_signals) return std::nullopt;
  std::string rest;
  rest.reserve(body.size() - (signals_end - signals_begin) + 2);
  rest.append(body, 0, signals_begin).append("{}").append(body, signals_end, std::string::npos);
  TrialUploadBody out;
  try {
    out.body = parse_object(rest);
  } catch (const ApiError&) {
    return std::nullopt;
  }
  // The rest must read as the body with exactly our signals taken out.
  const auto it = out.body.find("signals");
  if (it == out.body.end() || !it->is_object() || !it->empty()) return std::nullopt;
  out.signals = std::move(signals);
  return out;
}

}  // namespace

TrialUploadBody read_trial_upload(const std::string& body, const InputLimits& limits) {
  if (std::optional<TrialUploadBody> fast = read_fast(body, limits)) return std::move(*fast);
  return {parse_object(body), std::nullopt};
}

}  // namespace fftune::server
