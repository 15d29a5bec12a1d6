#pragma once
// A small validator of the subset of JSON Schema (2020-12, as OpenAPI 3.1 takes it) that the
// OpenAPI document and the job kinds' schemas use — written by hand as the tests' oracle, kept
// deliberately simple so that it can be read and trusted:
//   $ref (local, "#/…" into the root document), type (a name or a list), enum, const,
//   properties, required, additionalProperties (false or a schema), items, minItems, maxItems,
//   uniqueItems, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength, maxLength,
//   pattern (ECMAScript, searched), allOf, anyOf, oneOf.
// Annotations are ignored (description, default, examples, title, discriminator,
// contentMediaType, readOnly, x-…). Any other keyword is reported by unknown_keywords(), so that a schema
// cannot use a keyword this oracle would silently skip.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fftune::testing {

class SchemaCheck {
 public:
  using Json = nlohmann::json;

  /// `root` is what "#/…" references resolve in (an OpenAPI document, or a schema itself).
  explicit SchemaCheck(Json root) : root_(std::move(root)) {}

  /// The problems of `value` against `schema`, each "<JSON path>: <what>"; empty when valid.
  std::vector<std::string> check(const Json& value, const Json& schema, const std::string& path = "$") const;
  /// As check(), against the schema a "#/…" reference names.
  std::vector<std::string> check_ref(const Json& value, const std::string& ref, const std::string& path = "$") const;

  /// The node a "#/a/b/c" reference names (JSON pointer escapes ~0 ~1 decoded), or nullptr.
  const Json* resolve(const std::string& ref) const;

  /// Keywords of `schema` (and its subschemas) that are neither validated here nor annotations,
  /// each "<where>: <keyword>".
  static std::vector<std::string> unknown_keywords(const Json& schema, const std::string& where);

  const Json& root() const { return root_; }

 private:
  void check_into(const Json& value, const Json& schema, const std::string& path, std::vector<std::string>& out, int depth) const;
  Json root_;
};

}  // namespace fftune::testing
