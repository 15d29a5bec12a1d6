#pragma once
/// @file
/// Who may do what: the guard every request passes before the router looks for its endpoint.
///
/// Modes (fftuned serve --auth):
///  - off: every request is user "local" with the admin role. Only allowed on a loopback address
///    (main() refuses anything else).
///  - tokens: `Authorization: Bearer fftune_…` (token.h) on every request but the public ones
///    (GET /api/v1/health, the OpenAPI document, the login page). Browsers may instead present
///    the token in the `fftune_token` cookie the login form sets — for GET and HEAD only, so that
///    another site cannot make a logged-in browser create or delete anything (and the cookie is
///    SameSite=Strict besides). A token in the query string is refused: URLs end up in logs,
///    proxies and browser histories.
///  - proxy: a reverse proxy in front authenticates; fftuned trusts the user named in one request
///    header (--proxy-user-header) and gives every such user one role (--proxy-role). The proxy
///    must strip that header from what clients send. Requests without it are 401.
/// Roles: read may GET/HEAD; write may also POST/PATCH; admin may also DELETE and manage tokens
/// (/api/v1/tokens). 401 (with WWW-Authenticate: Bearer) without valid credentials — for report
/// pages a 303 to the login form instead — and 403 when the role may not.

#include <optional>
#include <string>

#include "server/auth/token.h"
#include "server/http/request.h"
#include "storage/repository.h"

namespace fftune::server {

enum class AuthMode { kOff, kTokens, kProxy };

/// "off" | "on" (= tokens) | "tokens" | "proxy", or nullopt.
std::optional<AuthMode> parse_auth_mode(const std::string& name);

struct AuthConfig {
  AuthMode mode = AuthMode::kOff;
  std::string proxy_user_header;  ///< lower-case header name (proxy mode)
  Role proxy_role = Role::kWrite;  ///< the role of every proxy-authenticated user
};

/// The name of the cookie the login form sets.
inline constexpr const char* kTokenCookie = "fftune_token";

/// The role a request needs: read for GET/HEAD, write for POST/PATCH/PUT, admin for DELETE and
/// for anything under /api/v1/tokens.
Role required_role(const std::string& method, const std::string& path);

/// True for requests anyone may make: GET/HEAD /api/v1/health, /openapi.json,
/// /api/v1/openapi.json, and GET/POST /login, POST /logout.
bool is_public(const std::string& method, const std::string& path);

/// The value of a cookie in a Cookie header, or nullopt.
std::optional<std::string> cookie_value(const std::string& cookie_header, const std::string& name);

class AccessGuard {
 public:
  /// `repo` must outlive the guard.
  AccessGuard(storage::Repository& repo, AuthConfig config);

  /// Authenticates and authorizes `request`: on success sets request.user and request.role and
  /// returns nullopt; otherwise returns the response to send instead (401, 403, or a 303 to the
  /// login form for a report page). Thread-safe.
  std::optional<Response> check(Request& request) const;

  /// Authenticates a token text (the login form). nullopt if it is not valid now.
  std::optional<Principal> authenticate_token(const std::string& token) const;

  AuthMode mode() const noexcept { return config_.mode; }

 private:
  storage::Repository& repo_;
  AuthConfig config_;
};

}  // namespace fftune::server
