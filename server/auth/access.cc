#include "server/auth/access.h"

#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cctype>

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

namespace {

bool is_loopback_sockaddr(const sockaddr* a) {
  if (a->sa_family == AF_INET) return (ntohl(reinterpret_cast<const sockaddr_in*>(a)->sin_addr.s_addr) >> 24) == 127;
  if (a->sa_family == AF_INET6) {
    const in6_addr& v6 = reinterpret_cast<const sockaddr_in6*>(a)->sin6_addr;
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
  }
  return false;
}

}  // namespace

bool is_loopback_address(const std::string& address) {
  in_addr v4{};
  if (::inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, address.c_str(), &v6) == 1) {
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_addr = v6;
    return is_loopback_sockaddr(reinterpret_cast<const sockaddr*>(&a));
  }
  if (address.empty()) return false;
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(address.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) return false;
  bool all = true;
  for (const addrinfo* p = found; p != nullptr; p = p->ai_next) all = all && is_loopback_sockaddr(p->ai_addr);
  ::freeaddrinfo(found);
  return all;
}

std::optional<std::string> bearer_credentials(std::string_view header) {
  // RFC 9110 sec. 11.1: the scheme is case-insensitive; one or more spaces follow it.
  constexpr std::string_view kScheme = "bearer";
  if (header.size() <= kScheme.size() || header[kScheme.size()] != ' ') return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(header[i])) != kScheme[i]) return std::nullopt;
  }
  std::string_view rest = header.substr(kScheme.size());
  while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
  while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.remove_suffix(1);
  if (rest.empty()) return std::nullopt;
  return std::string(rest);
}

std::optional<AuthMode> parse_auth_mode(const std::string& name) {
  if (name == "off") return AuthMode::kOff;
  if (name == "on" || name == "tokens") return AuthMode::kTokens;
  if (name == "proxy") return AuthMode::kProxy;
  return std::nullopt;
}

Role required_role(const Route& route) {
  if (starts_with_segment(route.pattern, "/api/v1/tokens")) return Role::kAdmin;
  if (route.method == "GET" || route.method == "HEAD" || route.method == "OPTIONS") return Role::kRead;
  if (route.method == "DELETE") return Role::kAdmin;
  return Role::kWrite;
}

bool is_public(const Route& route) {
  const std::string& p = route.pattern;
  if (route.method == "GET" && (p == "/api/v1/health" || p == "/openapi.json" || p == "/api/v1/openapi.json")) return true;
  if (p == "/login") return route.method == "GET" || route.method == "POST";
  return p == "/logout" && route.method == "POST";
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

std::optional<Response> AccessGuard::check(Request& request, const Route& route) const {
  if (config_.mode == AuthMode::kOff) return std::nullopt;  // user "local", role admin (Request's defaults)
  request.user.clear();
  request.role = Role::kRead;
  if (is_public(route)) return std::nullopt;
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
      token = bearer_credentials(*authorization);
      if (!token) return unauthorized(request, "the Authorization header must be \"Bearer <token>\"");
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

  const Role needed = required_role(route);
  if (principal.role < needed) {
    return problem(403, "Forbidden",
                   "user " + principal.user + " has the " + std::string(role_name(principal.role)) + " role; " + std::string(verb_needing(needed)) +
                       " needs " + std::string(role_name(needed)));
  }
  request.user = principal.user;
  request.role = principal.role;
  return std::nullopt;
}

}  // namespace fftune::server
