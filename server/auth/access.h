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
#include <string_view>

#include "server/auth/token.h"
#include "server/http/request.h"
#include "server/http/router.h"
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

/// The role a route needs: read for GET/HEAD, write for POST/PATCH/PUT, admin for DELETE and
/// for every route under /api/v1/tokens. Decided on the route the router matched (its method
/// and pattern, both fftune's own), never on the path a client spelt.
Role required_role(const Route& route);

/// True for the routes anyone may use: GET/HEAD /api/v1/health, /openapi.json,
/// /api/v1/openapi.json, and GET/POST /login, POST /logout.
bool is_public(const Route& route);

/// True if `address` (what `serve --listen` was given) is a loopback address: numeric IPv4 in
/// 127.0.0.0/8, ::1 (or ::ffff:127.x.y.z), or a host name every address of which is one of
/// those (e.g. localhost). A name that merely starts with "127." (127.0.0.1.example) is not.
bool is_loopback_address(const std::string& address);

/// The token of an `Authorization: Bearer <token>` header value (the scheme in any case, RFC
/// 9110 sec. 11.1), or nullopt for another scheme or no token.
std::optional<std::string> bearer_credentials(std::string_view header);

/// The value of a cookie in a Cookie header, or nullopt.
std::optional<std::string> cookie_value(const std::string& cookie_header, const std::string& name);

class AccessGuard {
 public:
  /// `repo` must outlive the guard.
  AccessGuard(storage::Repository& repo, AuthConfig config);

  /// Authenticates and authorizes `request` for `route` (the one the router matched; the body
  /// is not read yet): on success sets request.user and request.role and returns nullopt;
  /// otherwise returns the response to send instead (401, 403, or a 303 to the login form for a
  /// report page). Thread-safe.
  std::optional<Response> check(Request& request, const Route& route) const;

  /// Authenticates a token text (the login form). nullopt if it is not valid now.
  std::optional<Principal> authenticate_token(const std::string& token) const;

  AuthMode mode() const noexcept { return config_.mode; }

 private:
  storage::Repository& repo_;
  AuthConfig config_;
};

}  // namespace fftune::server
