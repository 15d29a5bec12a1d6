#pragma once
/// @file
/// Typed job params: the scalar fields of a params struct P — a core spec such as LearningSpec,
/// whose member initializers are the defaults — listed once with their JSON names, ranges and
/// descriptions. The JSON Schema properties of a kind (with P{}'s defaults) and the parse of a
/// request into a P both come from that one list, so a default or a range is written once and the
/// schema cannot say another than the code does (ParamTableTest, OpenApiParams).
///
/// Fields are optional: an absent one keeps the start value; a null is refused like any other
/// value of the wrong type. Required fields, ids and signals stay with the kind's own code;
/// unknown fields are refused before (JobRunner::submit, the closed params schema).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "server/http/problem.h"
#include "server/json/json_util.h"
#include "server/json/enum_names.h"

namespace fftune::server {

/// A bound of a number field: closed (≥, ≤) or open (>, <).
struct Bound {
  double value;
  bool open = false;
};
inline Bound above(double x) { return {x, true}; }
inline Bound at_least(double x) { return {x, false}; }
inline Bound below(double x) { return {x, true}; }
inline Bound at_most(double x) { return {x, false}; }

template <class P>
class ParamTable {
 public:
  /// `start`: what parse() begins from — P{} unless the kind's defaults differ from the core's.
  explicit ParamTable(P start = P{}) : start_(std::move(start)) {}

  /// An integer in [min, max] held in an int (or std::int64_t) member.
  template <class I>
  ParamTable& integer(std::string name, I P::*member, std::int64_t min, std::int64_t max, std::string description) {
    Json s = {{"type", "integer"}, {"minimum", min}, {"maximum", max}, {"default", start_.*member}, {"description", std::move(description)}};
    add(std::move(name), std::move(s), [member, min, max](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (!present(p, key, path)) return;
      out.*member = static_cast<I>(*optional_integer(p, key, path, min, max));
    }, [member](const P& v) { return Json(v.*member); });
    return *this;
  }

  /// A finite number within the bounds given. A start value that is not finite (an unbounded
  /// limit such as 1e300 or infinity) has no "default" in the schema: say so in the description.
  ParamTable& number(std::string name, double P::*member, std::optional<Bound> lo, std::optional<Bound> hi, std::string description) {
    Json s = bounded("number", lo, hi);
    const double d = start_.*member;
    if (std::isfinite(d) && std::abs(d) < 1e300) s["default"] = d;
    s["description"] = std::move(description);
    add(std::move(name), std::move(s), [member, lo, hi](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (present(p, key, path)) out.*member = checked_number(p, key, path, lo, hi);
    }, [member](const P& v) { return Json(v.*member); });
    return *this;
  }

  ParamTable& flag(std::string name, bool P::*member, std::string description) {
    Json s = {{"type", "boolean"}, {"default", start_.*member}, {"description", std::move(description)}};
    add(std::move(name), std::move(s), [member](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (!present(p, key, path)) return;
      out.*member = *optional_bool(p, key, path);
    }, [member](const P& v) { return Json(v.*member); });
    return *this;
  }

  /// One of the names of `names` (a NameTable of the member's enum).
  template <class E>
  ParamTable& choice(std::string name, E P::*member, const NameTable<E>& table, std::string description) {
    Json s = {{"enum", table.names()}, {"default", std::string(table.name(start_.*member))}, {"description", std::move(description)}};
    add(std::move(name), std::move(s), [member, &table](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (present(p, key, path)) out.*member = names::name_from(table, p, key, out.*member, path);
    }, [member, &table](const P& v) { return Json(std::string(table.name(v.*member))); });
    return *this;
  }

  /// A number with no default: absent, the member stays empty (the kind says what that means).
  ParamTable& optional(std::string name, std::optional<double> P::*member, std::optional<Bound> lo, std::optional<Bound> hi,
                       std::string description) {
    Json s = bounded("number", lo, hi);
    s["description"] = std::move(description);
    add(std::move(name), std::move(s), [member, lo, hi](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (present(p, key, path)) out.*member = checked_number(p, key, path, lo, hi);
    }, [member](const P& v) { return v.*member ? Json(*(v.*member)) : Json(nullptr); });
    return *this;
  }

  /// A non-empty list of at most `max_items` numbers, each within the bounds (an int element
  /// type: integers).
  template <class T>
  ParamTable& list(std::string name, std::vector<T> P::*member, std::size_t max_items, std::optional<Bound> lo, std::optional<Bound> hi,
                   std::string description) {
    const Json item = bounded(std::is_integral_v<T> ? "integer" : "number", lo, hi);
    Json s = {{"type", "array"}, {"items", item}, {"minItems", 1}, {"maxItems", max_items}, {"default", start_.*member},
              {"description", std::move(description)}};
    add(std::move(name), std::move(s), [member, max_items, lo, hi](const Json& p, const std::string& key, const std::string& path, P& out) {
      if (!present(p, key, path)) return;
      const auto it = p.find(key);
      const std::string where = join_path(path, key);
      if (!it->is_array() || it->empty() || it->size() > max_items)
        throw ApiError::bad_request("must be a list of 1 to " + std::to_string(max_items) + (std::is_integral_v<T> ? " integers" : " numbers"), where);
      std::vector<T> values;
      for (std::size_t i = 0; i < it->size(); ++i) {
        const std::string at = where + "[" + std::to_string(i) + "]";
        const double x = as_number((*it)[i], at);
        if constexpr (std::is_integral_v<T>) {
          if (x != std::floor(x) || std::abs(x) > 1e9) throw ApiError::bad_request("must be an integer", at);
        }
        check_bounds(x, lo, hi, at);
        values.push_back(static_cast<T>(x));
      }
      out.*member = std::move(values);
    }, [member](const P& v) { return Json(v.*member); });
    return *this;
  }

  /// The fields of `sub`, read into and written from the member `member` (a nested spec such as
  /// BandwidthSearchSpec::learning).
  template <class M>
  ParamTable& include(M P::*member, const ParamTable<M>& sub) {
    for (const auto& f : sub.fields_) {
      auto read = f.read;
      auto value = f.value;
      add(f.name, f.schema, [member, read](const Json& p, const std::string& key, const std::string& path, P& out) { read(p, key, path, out.*member); },
          [member, value](const P& v) { return value(v.*member); });
    }
    return *this;
  }

  /// {"name": {"type", ranges, "default", "description"}, …} for a params schema's properties.
  Json properties() const {
    Json out = Json::object();
    for (const auto& f : fields_) out[f.name] = f.schema;
    return out;
  }

  /// The start value with every field of `params` present checked and read.
  /// @throws ApiError 400 naming "path.field" (wrong type, out of range, not a known name).
  P parse(const Json& params, const std::string& path) const {
    P out = start_;
    for (const auto& f : fields_) f.read(params, f.name, path, out);
    return out;
  }

  /// Writes every field of `value` (defaults included) into `params`, an empty optional as null
  /// (which parse() refuses): the tests' round trip of what parse() read.
  void write(const P& value, Json& params) const {
    for (const auto& f : fields_) params[f.name] = f.value(value);
  }

 private:
  template <class>
  friend class ParamTable;
  using Reader = std::function<void(const Json&, const std::string&, const std::string&, P&)>;
  using Writer = std::function<Json(const P&)>;
  struct Field {
    std::string name;
    Json schema;
    Reader read;
    Writer value;
  };

  void add(std::string name, Json schema, Reader read, Writer value) {
    fields_.push_back({std::move(name), std::move(schema), std::move(read), std::move(value)});
  }

  /// The shortest of %.15g … %.17g that reads back as x ("0", "1", "0.003").
  static std::string number_text(double x) {
    char buf[40];
    for (int digits = 15; digits <= 17; ++digits) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, x);
      if (std::strtod(buf, nullptr) == x) break;
    }
    return buf;
  }
  /// Whether `key` is given. A null is not "absent": it is refused, so that a client that sends
  /// one learns the field is not optional in that way (leave it out for the default).
  static bool present(const Json& p, const std::string& key, const std::string& path) {
    const auto it = p.find(key);
    if (it == p.end()) return false;
    if (it->is_null()) throw ApiError::bad_request("must be a value, not null (leave the field out for its default)", join_path(path, key));
    return true;
  }
  /// {"type": type} with the bounds as JSON Schema says them.
  static Json bounded(const char* type, const std::optional<Bound>& lo, const std::optional<Bound>& hi) {
    Json s = {{"type", type}};
    if (lo) s[lo->open ? "exclusiveMinimum" : "minimum"] = lo->value;
    if (hi) s[hi->open ? "exclusiveMaximum" : "maximum"] = hi->value;
    return s;
  }
  /// The finite number params[key], within the bounds. @throws ApiError 400 naming path.key.
  static double checked_number(const Json& p, const std::string& key, const std::string& path, const std::optional<Bound>& lo,
                               const std::optional<Bound>& hi) {
    const double v = *optional_number(p, key, path);
    check_bounds(v, lo, hi, join_path(path, key));
    return v;
  }
  static void check_bounds(double v, const std::optional<Bound>& lo, const std::optional<Bound>& hi, const std::string& where) {
    const bool low_ok = !lo || (lo->open ? v > lo->value : v >= lo->value);
    const bool high_ok = !hi || (hi->open ? v < hi->value : v <= hi->value);
    if (!low_ok || !high_ok) throw ApiError::bad_request("must be " + range_text(lo, hi), where);
  }
  static std::string range_text(const std::optional<Bound>& lo, const std::optional<Bound>& hi) {
    if (lo && hi)
      return std::string("in ") + (lo->open ? "(" : "[") + number_text(lo->value) + ", " + number_text(hi->value) + (hi->open ? ")" : "]");
    if (lo) return std::string(lo->open ? "> " : "≥ ") + number_text(lo->value);
    return std::string(hi->open ? "< " : "≤ ") + number_text(hi->value);
  }

  P start_;
  std::vector<Field> fields_;
};

}  // namespace fftune::server
