#pragma once
/// @file
/// What a caller may do, as the access guard (server/auth/access.h) decides it and handlers read
/// it from the request: read may GET and HEAD; write may also create and run (POST, PATCH); admin
/// may also delete and manage tokens. Ordered: a higher role may do all a lower one may.

#include <optional>
#include <utility>
#include <string_view>

namespace fftune::server {

enum class Role { kRead, kWrite, kAdmin };

/// The one name table of Role: the API's, the tokens table's and the command line's spelling.
inline constexpr std::pair<Role, std::string_view> kRoleNames[] = {{Role::kRead, "read"}, {Role::kWrite, "write"}, {Role::kAdmin, "admin"}};

/// "read" | "write" | "admin", or nullopt for anything else (case-sensitive).
constexpr std::optional<Role> parse_role(std::string_view name) {
  for (const auto& [role, text] : kRoleNames) {
    if (text == name) return role;
  }
  return std::nullopt;
}

constexpr std::string_view role_name(Role role) {
  for (const auto& [r, text] : kRoleNames) {
    if (r == role) return text;
  }
  return "read";
}

}  // namespace fftune::server
