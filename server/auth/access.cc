#include "server/auth/access.h"

#include <spdlog/spdlog.h>

#include "server/http/problem.h"
#include "storage/clock.h"

namespace fftune::server {
namespace {

bool starts_with_segment(const std::string& path, const std::string& prefix) {
  return path == prefix || (path.starts_with(prefix) && path[prefix.size()] == '/');
}

/// Report pages and the root are read by browsers: a missing login sends them to the form.
bool is_browser_page(const std::string& path) { return path == "/" || starts_with_segment(path, "/reports"); }

std::string percent_escape(const std::string& text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

/// The path with its query, for the login form's ?next=.
std::string path_with_query(const Request& request) {
  std::string out = request.path;
  char sep = '?';
  for (const auto& [k, v] : request.query) {
    out += sep + percent_escape(k) + "=" + percent_escape(v);
    sep = '&';
  }
  return out;
}

Response unauthorized(const Request& request, const std::string& detail) {
  if ((request.method == "GET" || request.method == "HEAD") && is_browser_page(request.path)) {
    Response r = Response::html(303, "<!doctype html><title>Log in</title><p><a href=\"/login\">Log in</a> to read fftune's reports.</p>");
    r.headers["Location"] = "/login?next=" + percent_escape(path_with_query(request));
    return r;
  }
  Response r = problem(401, "Unauthorized", detail);
  r.headers["WWW-Authenticate"] = "Bearer realm=\"fftune\"";
  return r;
}

std::string_view verb_needing(Role role) {
  switch (role) {
    case Role::kRead: return "reading";
    case Role::kWrite: return "creating and running";
    case Role::kAdmin: return "deleting and managing tokens";
  }
  return "this";
}

}  // namespace

std::optional<AuthMode> parse_auth_mode(const std::string& name) {
  if (name == "off") return AuthMode::kOff;
  if (name == "on" || name == "tokens") return AuthMode::kTokens;
  if (name == "proxy") return AuthMode::kProxy;
  return std::nullopt;
}

Role required_role(const std::string& method, const std::string& path) {
  if (starts_with_segment(path, "/api/v1/tokens")) return Role::kAdmin;
  if (method == "GET" || method == "HEAD" || method == "OPTIONS") return Role::kRead;
  if (method == "DELETE") return Role::kAdmin;
  return Role::kWrite;
}

bool is_public(const std::string& method, const std::string& path) {
  const bool read = method == "GET" || method == "HEAD";
  if (read && (path == "/api/v1/health" || path == "/openapi.json" || path == "/api/v1/openapi.json")) return true;
  if (path == "/login") return read || method == "POST";
  return path == "/logout" && method == "POST";
}

std::optional<std::string> cookie_value(const std::string& cookie_header, const std::string& name) {
  std::size_t pos = 0;
  while (pos < cookie_header.size()) {
    std::size_t end = cookie_header.find(';', pos);
    if (end == std::string::npos) end = cookie_header.size();
    std::string_view pair(cookie_header.data() + pos, end - pos);
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == name) return std::string(pair.substr(eq + 1));
    pos = end + 1;
  }
  return std::nullopt;
}

AccessGuard::AccessGuard(storage::Repository& repo, AuthConfig config) : repo_(repo), config_(std::move(config)) {}

std::optional<Principal> AccessGuard::authenticate_token(const std::string& token) const {
  const TokenCheck check = verify_token(repo_, token, storage::system_clock_utc_iso8601());
  if (!check.principal) {
    spdlog::warn("token refused at login: {} (key id {})", rejection_reason(check.rejection), check.key_id.empty() ? "-" : check.key_id);
  }
  return check.principal;
}

std::optional<Response> AccessGuard::check(Request& request) const {
  if (config_.mode == AuthMode::kOff) return std::nullopt;  // user "local", role admin (Request's defaults)
  request.user.clear();
  request.role = "read";
  if (is_public(request.method, request.path)) return std::nullopt;
  for (const char* name : {"access_token", "token", "bearer", "api_key"}) {
    if (request.query.count(name) != 0) {
      return problem(400, "Bad Request",
                     std::string("a token in the query string (?") + name +
                         "=) is refused: URLs end up in logs and browser histories; send it as the header Authorization: Bearer <token>",
                     name);
    }
  }

  Principal principal;
  if (config_.mode == AuthMode::kProxy) {
    const std::optional<std::string> user = request.header(config_.proxy_user_header);
    if (!user) return unauthorized(request, "no " + config_.proxy_user_header + " header: this fftuned trusts the reverse proxy in front of it to authenticate");
    if (!is_valid_user_name(*user)) return unauthorized(request, "the " + config_.proxy_user_header + " header does not name a valid user (1 … 64 of letters, digits, . _ @ -)");
    principal = Principal{*user, config_.proxy_role};
  } else {
    std::optional<std::string> token;
    bool from_cookie = false;
    if (const auto authorization = request.header("authorization")) {
      constexpr std::string_view kBearer = "Bearer ";
      if (!authorization->starts_with(kBearer)) return unauthorized(request, "the Authorization header must be \"Bearer <token>\"");
      token = authorization->substr(kBearer.size());
    } else if (const auto cookies = request.header("cookie")) {
      token = cookie_value(*cookies, kTokenCookie);
      from_cookie = token.has_value();
    }
    if (!token) return unauthorized(request, "authentication required: send Authorization: Bearer <token> (fftuned token create prints one)");
    if (from_cookie && request.method != "GET" && request.method != "HEAD") {
      return unauthorized(request, "the login cookie is good for reading only; send " + request.method + " requests with Authorization: Bearer <token>");
    }
    const TokenCheck check = verify_token(repo_, *token, storage::system_clock_utc_iso8601());
    if (!check.principal) {
      spdlog::warn("{} {}: token refused: {} (key id {})", request.method, request.path, rejection_reason(check.rejection),
                   check.key_id.empty() ? "-" : check.key_id);
      // One text for every reason: which one applies is not told to whoever holds the token.
      return unauthorized(request, "the token is not valid (unknown, revoked or expired)");
    }
    principal = *check.principal;
  }

  const Role needed = required_role(request.method, request.path);
  if (principal.role < needed) {
    return problem(403, "Forbidden",
                   "user " + principal.user + " has the " + std::string(role_name(principal.role)) + " role; " + std::string(verb_needing(needed)) +
                       " needs " + std::string(role_name(needed)));
  }
  request.user = principal.user;
  request.role = std::string(role_name(principal.role));
  return std::nullopt;
}

}  // namespace fftune::server
