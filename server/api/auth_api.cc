// The login form for browsers, the caller's identity, and token management for admins
// (server/auth/access.h says who may call what).
#include <spdlog/spdlog.h>

#include "core/common/error.h"
#include "server/api/api.h"
#include "server/auth/token.h"
#include "server/http/problem.h"
#include "server/http/router.h"
#include "storage/clock.h"
#include "web/report/report_pages.h"

namespace fftune::server {
namespace {

/// Where the login form may send the browser back to: a path on this server, nothing else
/// (an open redirect would let a link to /login forward the user to another site).
/// Browsers drop TAB, CR and LF from URLs and read \ as /, so "/<TAB>/evil.example" is
/// "//evil.example" to them: any control character, space, backslash or non-ASCII byte is
/// refused outright, and the path part must be canonical (server/http/router.h).
std::string safe_next(const std::optional<std::string>& next) {
  constexpr const char* kFallback = "/reports";
  if (!next || next->empty() || next->front() != '/' || next->size() > 2000) return kFallback;
  for (const unsigned char c : *next) {
    if (c <= 0x20 || c >= 0x7f || c == '\\') return kFallback;
  }
  if (non_canonical_path(next->substr(0, next->find_first_of("?#")))) return kFallback;
  return *next;
}

std::string_view auth_mode_name(const App& app) {
  if (app.access == nullptr) return "off";
  switch (app.access->mode()) {
    case AuthMode::kOff: return "off";
    case AuthMode::kTokens: return "tokens";
    case AuthMode::kProxy: return "proxy";
  }
  return "off";
}

/// A token as listed: never its salt or hash.
Json token_json(const storage::TokenRecord& t, const std::string& now) {
  return {{"key_id", t.key_id},         {"user", t.user},
          {"role", t.role},             {"status", token_status(t, now)},
          {"created_at", t.created_at}, {"created_by", t.created_by},
          {"expires_at", t.expires_at.empty() ? Json(nullptr) : Json(t.expires_at)},
          {"revoked_at", t.revoked_at.empty() ? Json(nullptr) : Json(t.revoked_at)}};
}

}  // namespace

void register_auth_api(Router& router, App& app) {
  router.get("/login", "the login form: a token for reading the report pages in a browser (HTML)", [&app](const Request& req) {
    if (app.access == nullptr || app.access->mode() != AuthMode::kTokens) {
      return Response::html(200, report::render_message("No login needed", "This fftuned does not ask for tokens (authentication is " +
                                                                               std::string(auth_mode_name(app)) + ")."));
    }
    return Response::html(200, report::render_login(safe_next(req.query_value("next")), ""));
  });

  // cpp-httplib parses an application/x-www-form-urlencoded body into the parameters, so the
  // form's token and next arrive through req.query.
  router.post("/login", "log in with a token (form: token, next) → the token in an HttpOnly cookie, 303 to next", [&app](const Request& req) {
    const std::string next = safe_next(req.query_value("next"));
    if (app.access == nullptr || app.access->mode() != AuthMode::kTokens) {
      Response r = Response::html(303, "");
      r.headers["Location"] = next;
      return r;
    }
    const std::string token = req.query_value("token").value_or("");
    const std::optional<Principal> who = app.access->authenticate_token(token);
    if (!who) return Response::html(401, report::render_login(next, "That token is not valid (unknown, revoked or expired)."));
    Response r = Response::html(303, "");
    r.headers["Location"] = next;
    // HttpOnly: no script reads it; SameSite=Strict: no other site's page sends it; and the
    // guard honours it for GET and HEAD only.
    r.headers["Set-Cookie"] = std::string(kTokenCookie) + "=" + token + "; Path=/; HttpOnly; SameSite=Strict; Max-Age=2592000";
    spdlog::info("user {} logged in (role {})", who->user, role_name(who->role));
    return r;
  });

  router.post("/logout", "forget the login cookie → 303 to /login", [](const Request&) {
    Response r = Response::html(303, "");
    r.headers["Location"] = "/login";
    r.headers["Set-Cookie"] = std::string(kTokenCookie) + "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0";
    return r;
  });

  router.get("/api/v1/me", "who the caller is: user, role, and the daemon's authentication mode", [&app](const Request& req) {
    return Response::json(200, dump({{"user", req.user}, {"role", std::string(role_name(req.role))}, {"auth", auth_mode_name(app)}}));
  });

  router.get("/api/v1/tokens", "admin: every token (key id, user, role, status; never the secret)", [&app](const Request&) {
    const std::string now = storage::system_clock_utc_iso8601();
    Json items = Json::array();
    for (const storage::TokenRecord& t : app.repo.list_tokens()) items.push_back(token_json(t, now));
    return Response::json(200, dump({{"items", items}, {"total", items.size()}}));
  });

  router.post("/api/v1/tokens", "admin: issue a token {\"user\",\"role\",\"valid_days\"} → 201 with the token, shown once", [&app](const Request& req) {
    const Json body = parse_object(req.body);
    const std::string user = require_string(body, "user", "", 64);
    const std::string role_text = require_string(body, "role", "", 16);
    const std::optional<Role> role = parse_role(role_text);
    if (!role) throw ApiError::bad_request("unknown role \"" + role_text + "\"; the roles are read, write, admin", "role");
    const std::optional<std::int64_t> days = optional_integer(body, "valid_days", "", 1, 36500);
    IssuedToken issued;
    try {
      issued = issue_token(app.repo, user, *role, days ? std::optional<int>(static_cast<int>(*days)) : std::nullopt, req.user);
    } catch (const InvalidArgument& e) {
      throw ApiError::bad_request(e.reason(), e.field());
    }
    Json out = token_json(issued.record, storage::system_clock_utc_iso8601());
    out["token"] = issued.token;
    Response r = Response::json(201, dump(out));
    r.headers["Location"] = "/api/v1/tokens/" + issued.record.key_id;
    r.headers["Cache-Control"] = "no-store";
    return r;
  });

  router.del("/api/v1/tokens/{key_id}", "admin: revoke a token (it stops working at once)", [&app](const Request& req) {
    const std::string key_id = req.path_params.at("key_id");
    if (!app.repo.revoke_token(key_id)) throw ApiError::not_found("no token with key id \"" + key_id + "\"");
    const std::optional<storage::TokenRecord> t = app.repo.get_token(key_id);
    spdlog::info("token {} of user {} revoked by {}", key_id, t ? t->user : "?", req.user);
    return Response::json(200, dump(t ? token_json(*t, storage::system_clock_utc_iso8601()) : Json{{"key_id", key_id}, {"status", "revoked"}}));
  });
}

}  // namespace fftune::server
