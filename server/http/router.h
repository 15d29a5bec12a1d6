#pragma once
/// @file
/// Maps (method, path pattern) to handlers. Patterns are literal segments and "{name}"
/// parameters, e.g. "/api/v1/axes/{id}/trials"; a parameter matches one non-empty segment.
///
/// A request passes two steps (docs/reliability.md "Hostile clients"):
///  1. admit(): from its head alone — before any body byte is read — the path is checked to be
///     canonical (else 400), the route is matched (else 404/405) and the guard decides on the
///     route it matched (401/403). The guard never sees a raw path: `//`, `/./`, `/../`, a
///     trailing `/` and percent-encoded `/`, `\`, `.` and NUL are refused before it runs, so the
///     route the guard judges is the route the handler runs.
///  2. run(): the handler of the admitted route, with the body.
/// dispatch() is both at once. Neither throws: handler exceptions become problem+json responses.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/request.h"

namespace fftune::server {

using Handler = std::function<Response(const Request&)>;

/// How large a body a route takes.
enum class BodyLimit {
  kSmall,    ///< a small JSON document: at most kSmallBodyBytes (the default of every route)
  kSignals,  ///< signals or models (uploads, references, jobs with arrays): the daemon's --max-body-mb
};
inline constexpr std::size_t kSmallBodyBytes = std::size_t{1} << 20;

struct Route {
  std::string method;
  std::string pattern;
  std::string summary;  ///< one line for the route listing and the OpenAPI document
  Handler handler;
  BodyLimit body = BodyLimit::kSmall;
  std::vector<std::string> segments;  ///< the pattern split at '/'
};

/// Runs once a request's route is known, before its body is read: returns the response to send
/// instead (e.g. 401, 403), or nullopt to go on with the (possibly amended: user, role) request.
using Guard = std::function<std::optional<Response>(Request&, const Route&)>;

/// What admit() decided.
struct Admission {
  const Route* route = nullptr;     ///< the matched route; null when refused
  std::optional<Response> refusal;  ///< set when the request is not to be run (400, 404, 405, 401, 403)
};

class Router {
 public:
  /// Registers a route. @throws std::logic_error on a duplicate (method, pattern) or a pattern
  /// that is not canonical (it must start with '/' and have no empty segment).
  void add(std::string method, std::string pattern, std::string summary, Handler handler, BodyLimit body = BodyLimit::kSmall);
  void get(std::string pattern, std::string summary, Handler h) { add("GET", std::move(pattern), std::move(summary), std::move(h)); }
  void post(std::string pattern, std::string summary, Handler h, BodyLimit body = BodyLimit::kSmall) {
    add("POST", std::move(pattern), std::move(summary), std::move(h), body);
  }
  void patch(std::string pattern, std::string summary, Handler h, BodyLimit body = BodyLimit::kSmall) {
    add("PATCH", std::move(pattern), std::move(summary), std::move(h), body);
  }
  void del(std::string pattern, std::string summary, Handler h) { add("DELETE", std::move(pattern), std::move(summary), std::move(h)); }

  /// Step 1 (see the file comment) on a request without its body: fills request.path_params,
  /// and whatever the guard sets (user, role). HEAD is matched as GET; a refusal of a HEAD has
  /// no body. Thread-safety: safe for concurrent calls once all routes are added.
  Admission admit(Request& request) const;
  /// Step 2: runs `route`'s handler (admit() returned it for this request). A HEAD answer is the
  /// GET answer without its body, with the body's Content-Length.
  Response run(const Route& route, Request request) const;
  /// admit() and run().
  Response dispatch(Request request) const;

  const std::vector<Route>& routes() const noexcept { return routes_; }

  /// Installs the guard every matched request passes before its handler.
  void set_guard(Guard guard) { guard_ = std::move(guard); }

 private:
  std::vector<Route> routes_;
  Guard guard_;
};

/// Splits "/a/b/c" into {"a","b","c"} (empty segments dropped).
std::vector<std::string> split_path(const std::string& path);

/// Why a request path is not canonical, or nullopt if it is. `raw_path` is the request
/// target's path as sent (before percent-decoding, without the query). Canonical: starts with
/// '/'; no empty segment (`//`, a trailing `/` other than the root), no `.` or `..` segment
/// (also percent-encoded), no percent-encoded `/`, `\`, NUL or control character, every `%`
/// followed by two hex digits, no raw control character, space or backslash.
std::optional<std::string> non_canonical_path(std::string_view raw_path);

}  // namespace fftune::server
