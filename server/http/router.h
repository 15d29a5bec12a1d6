#pragma once
/// @file
/// Maps (method, path pattern) to handlers. Patterns are literal segments and "{name}"
/// parameters, e.g. "/api/v1/axes/{id}/trials"; a parameter matches one non-empty segment.
/// Dispatch never throws: handler exceptions become problem+json responses.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "server/http/request.h"

namespace fftune::server {

using Handler = std::function<Response(const Request&)>;
/// Runs before any endpoint is looked up; returns the response to send instead (e.g. 401), or
/// nullopt to go on with the (possibly amended) request.
using Guard = std::function<std::optional<Response>(Request&)>;

struct Route {
  std::string method;
  std::string pattern;
  std::string summary;  ///< one line for the route listing (and the OpenAPI document later)
  Handler handler;
};

class Router {
 public:
  /// Registers a route. @throws std::logic_error on a duplicate (method, pattern).
  void add(std::string method, std::string pattern, std::string summary, Handler handler);
  void get(std::string pattern, std::string summary, Handler h) { add("GET", std::move(pattern), std::move(summary), std::move(h)); }
  void post(std::string pattern, std::string summary, Handler h) { add("POST", std::move(pattern), std::move(summary), std::move(h)); }
  void patch(std::string pattern, std::string summary, Handler h) { add("PATCH", std::move(pattern), std::move(summary), std::move(h)); }
  void del(std::string pattern, std::string summary, Handler h) { add("DELETE", std::move(pattern), std::move(summary), std::move(h)); }

  /// Finds the route, fills request.path_params and runs the handler. 404 when no pattern
  /// matches, 405 (with Allow) when only other methods match. HEAD is served as GET without body.
  /// Thread-safety: safe for concurrent calls once all routes are added.
  Response dispatch(Request request) const;

  const std::vector<Route>& routes() const noexcept { return routes_; }

  /// Installs the guard every request passes first (before dispatch starts).
  void set_guard(Guard guard) { guard_ = std::move(guard); }

 private:
  std::vector<Route> routes_;
  Guard guard_;
};

/// Splits "/a/b/c" into {"a","b","c"} (empty segments dropped).
std::vector<std::string> split_path(const std::string& path);

}  // namespace fftune::server
