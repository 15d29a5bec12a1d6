#include "tests/server/json_schema_check.h"

#include <cmath>
#include <regex>
#include <set>

namespace fftune::testing {
namespace {

using Json = nlohmann::json;

const std::set<std::string>& validated() {
  static const std::set<std::string> k{"$ref",      "type",     "enum",     "const",       "properties",       "required",
                                       "additionalProperties", "items",    "minItems", "maxItems",    "uniqueItems",
                                       "minimum",   "maximum",  "exclusiveMinimum",    "exclusiveMaximum", "minLength",
                                       "maxLength", "pattern",  "allOf",    "anyOf",       "oneOf"};
  return k;
}

const std::set<std::string>& annotations() {
  static const std::set<std::string> k{"description", "default", "examples", "title", "discriminator", "contentMediaType", "readOnly"};
  return k;
}

bool is_type(const Json& v, const std::string& type) {
  if (type == "null") return v.is_null();
  if (type == "boolean") return v.is_boolean();
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "number") return v.is_number();
  if (type == "integer") return v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  return false;
}

std::string brief(const Json& v) {
  std::string s = v.dump();
  return s.size() > 80 ? s.substr(0, 77) + "…" : s;
}

std::string decode_pointer_token(std::string t) {
  for (std::size_t p = 0; (p = t.find("~1", p)) != std::string::npos;) t.replace(p, 2, "/");
  for (std::size_t p = 0; (p = t.find("~0", p)) != std::string::npos;) t.replace(p, 2, "~");
  return t;
}

}  // namespace

const Json* SchemaCheck::resolve(const std::string& ref) const {
  if (ref.rfind("#", 0) != 0) return nullptr;
  const Json* node = &root_;
  std::size_t at = 1;
  while (at < ref.size()) {
    if (ref[at] != '/') return nullptr;
    const std::size_t next = ref.find('/', at + 1);
    const std::string token = decode_pointer_token(ref.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    if (node->is_object()) {
      const auto it = node->find(token);
      if (it == node->end()) return nullptr;
      node = &*it;
    } else if (node->is_array()) {
      std::size_t i = 0;
      try {
        i = std::stoul(token);
      } catch (...) {
        return nullptr;
      }
      if (i >= node->size()) return nullptr;
      node = &(*node)[i];
    } else {
      return nullptr;
    }
    if (next == std::string::npos) break;
    at = next;
  }
  return node;
}

std::vector<std::string> SchemaCheck::check(const Json& value, const Json& schema, const std::string& path) const {
  std::vector<std::string> out;
  check_into(value, schema, path, out, 0);
  return out;
}

std::vector<std::string> SchemaCheck::check_ref(const Json& value, const std::string& ref, const std::string& path) const {
  return check(value, Json{{"$ref", ref}}, path);
}

void SchemaCheck::check_into(const Json& v, const Json& s, const std::string& path, std::vector<std::string>& out, int depth) const {
  if (depth > 200) {
    out.push_back(path + ": schema nesting too deep (a $ref cycle?)");
    return;
  }
  if (s.is_boolean()) {
    if (!s.get<bool>()) out.push_back(path + ": no value is allowed here");
    return;
  }
  if (!s.is_object()) {
    out.push_back(path + ": the schema is not an object: " + brief(s));
    return;
  }
  if (const auto it = s.find("$ref"); it != s.end()) {
    const Json* target = resolve(it->get<std::string>());
    if (!target) {
      out.push_back(path + ": unresolved $ref " + it->get<std::string>());
    } else {
      check_into(v, *target, path, out, depth + 1);
    }
  }
  if (const auto it = s.find("type"); it != s.end()) {
    bool ok = false;
    if (it->is_string()) ok = is_type(v, *it);
    else for (const auto& t : *it) ok = ok || is_type(v, t);
    if (!ok) {
      out.push_back(path + ": " + brief(v) + " is not of type " + it->dump());
      return;  // the other keywords would only repeat it
    }
  }
  if (const auto it = s.find("const"); it != s.end() && v != *it) out.push_back(path + ": " + brief(v) + " is not " + it->dump());
  if (const auto it = s.find("enum"); it != s.end()) {
    bool found = false;
    for (const auto& e : *it) found = found || e == v;
    if (!found) out.push_back(path + ": " + brief(v) + " is not one of " + it->dump());
  }
  if (v.is_number()) {
    const double x = v.get<double>();
    if (const auto it = s.find("minimum"); it != s.end() && x < it->get<double>()) out.push_back(path + ": " + brief(v) + " < minimum " + it->dump());
    if (const auto it = s.find("maximum"); it != s.end() && x > it->get<double>()) out.push_back(path + ": " + brief(v) + " > maximum " + it->dump());
    if (const auto it = s.find("exclusiveMinimum"); it != s.end() && !(x > it->get<double>()))
      out.push_back(path + ": " + brief(v) + " is not > " + it->dump());
    if (const auto it = s.find("exclusiveMaximum"); it != s.end() && !(x < it->get<double>()))
      out.push_back(path + ": " + brief(v) + " is not < " + it->dump());
  }
  if (v.is_string()) {
    // Lengths in code points, as JSON Schema counts them.
    std::size_t length = 0;
    for (unsigned char c : v.get_ref<const std::string&>()) length += (c & 0xC0) != 0x80;
    if (const auto it = s.find("minLength"); it != s.end() && length < it->get<std::size_t>()) out.push_back(path + ": shorter than " + it->dump());
    if (const auto it = s.find("maxLength"); it != s.end() && length > it->get<std::size_t>()) out.push_back(path + ": longer than " + it->dump());
    if (const auto it = s.find("pattern"); it != s.end() && !std::regex_search(v.get<std::string>(), std::regex(it->get<std::string>())))
      out.push_back(path + ": " + brief(v) + " does not match " + it->dump());
  }
  if (v.is_array()) {
    if (const auto it = s.find("minItems"); it != s.end() && v.size() < it->get<std::size_t>()) out.push_back(path + ": fewer than " + it->dump() + " items");
    if (const auto it = s.find("maxItems"); it != s.end() && v.size() > it->get<std::size_t>()) out.push_back(path + ": more than " + it->dump() + " items");
    if (const auto it = s.find("uniqueItems"); it != s.end() && it->get<bool>()) {
      for (std::size_t i = 0; i < v.size(); ++i)
        for (std::size_t j = i + 1; j < v.size(); ++j)
          if (v[i] == v[j]) out.push_back(path + ": items " + std::to_string(i) + " and " + std::to_string(j) + " are equal");
    }
    if (const auto it = s.find("items"); it != s.end()) {
      for (std::size_t i = 0; i < v.size(); ++i) check_into(v[i], *it, path + "[" + std::to_string(i) + "]", out, depth + 1);
    }
  }
  if (v.is_object()) {
    if (const auto it = s.find("required"); it != s.end()) {
      for (const auto& name : *it)
        if (!v.contains(name.get<std::string>())) out.push_back(path + ": missing required property \"" + name.get<std::string>() + "\"");
    }
    const auto props = s.find("properties");
    const auto additional = s.find("additionalProperties");
    for (const auto& [key, value] : v.items()) {
      const std::string p = path + "." + key;
      if (props != s.end() && props->contains(key)) {
        check_into(value, (*props)[key], p, out, depth + 1);
      } else if (additional != s.end()) {
        if (additional->is_boolean() && !additional->get<bool>()) out.push_back(p + ": not a property the schema describes");
        else if (additional->is_object()) check_into(value, *additional, p, out, depth + 1);
      }
    }
  }
  if (const auto it = s.find("allOf"); it != s.end()) {
    for (const auto& sub : *it) check_into(v, sub, path, out, depth + 1);
  }
  if (const auto it = s.find("anyOf"); it != s.end()) {
    std::vector<std::string> first;
    bool any = false;
    for (const auto& sub : *it) {
      std::vector<std::string> problems;
      check_into(v, sub, path, problems, depth + 1);
      if (problems.empty()) {
        any = true;
        break;
      }
      if (first.empty()) first = problems;
    }
    if (!any) out.push_back(path + ": matches none of anyOf (the first: " + (first.empty() ? "" : first.front()) + ")");
  }
  if (const auto it = s.find("oneOf"); it != s.end()) {
    int matches = 0;
    std::vector<std::vector<std::string>> problems(it->size());
    for (std::size_t i = 0; i < it->size(); ++i) {
      check_into(v, (*it)[i], path, problems[i], depth + 1);
      matches += problems[i].empty();
    }
    if (matches != 1) {
      std::string why;
      // With a discriminator, say why the alternative the value names does not fit.
      if (const auto d = s.find("discriminator"); matches == 0 && d != s.end() && v.is_object()) {
        const std::string property = d->at("propertyName");
        if (v.contains(property) && v[property].is_string() && d->contains("mapping") && (*d)["mapping"].contains(v[property].get<std::string>())) {
          const std::string ref = (*d)["mapping"][v[property].get<std::string>()];
          for (std::size_t i = 0; i < it->size(); ++i) {
            if ((*it)[i].value("$ref", "") == ref) {
              for (const auto& p : problems[i]) out.push_back(p);
              return;
            }
          }
        }
      }
      if (matches == 0)
        for (std::size_t i = 0; i < problems.size(); ++i) why += " [" + std::to_string(i) + "] " + problems[i].front();
      out.push_back(path + ": matches " + std::to_string(matches) + " of oneOf, not exactly one" + why);
    }
  }
}

std::vector<std::string> SchemaCheck::unknown_keywords(const Json& s, const std::string& where) {
  std::vector<std::string> out;
  if (s.is_boolean()) return out;
  if (!s.is_object()) return {where + ": not a schema"};
  for (const auto& [key, value] : s.items()) {
    if (validated().count(key) || annotations().count(key) || key.rfind("x-", 0) == 0) continue;
    out.push_back(where + ": " + key);
  }
  auto sub = [&](const Json& schema, const std::string& w) {
    for (auto& u : unknown_keywords(schema, w)) out.push_back(std::move(u));
  };
  if (const auto it = s.find("properties"); it != s.end() && it->is_object())
    for (const auto& [k, v] : it->items()) sub(v, where + ".properties." + k);
  if (const auto it = s.find("items"); it != s.end()) sub(*it, where + ".items");
  if (const auto it = s.find("additionalProperties"); it != s.end() && it->is_object()) sub(*it, where + ".additionalProperties");
  for (const char* k : {"allOf", "anyOf", "oneOf"}) {
    if (const auto it = s.find(k); it != s.end() && it->is_array())
      for (std::size_t i = 0; i < it->size(); ++i) sub((*it)[i], where + "." + k + "[" + std::to_string(i) + "]");
  }
  return out;
}

}  // namespace fftune::testing
