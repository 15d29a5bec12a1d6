#pragma once
/// @file
/// Transport-neutral request and response values. Handlers see only these; cpp-httplib stays
/// behind http_server.cc (STYLE.md "Server").

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "server/http/role.h"

namespace fftune::server {

/// An HTTP request as the router hands it to a handler.
struct Request {
  std::string method;                          ///< "GET", "POST", …
  std::string path;                            ///< without the query string, percent-decoded
  /// The path as the client sent it (before percent-decoding), for the canonical-path check
  /// (router.h); empty: the same as path.
  std::string raw_path;
  std::multimap<std::string, std::string> query;
  std::map<std::string, std::string> headers;  ///< keys lower-case
  std::string body;
  std::map<std::string, std::string> path_params;  ///< from "{name}" segments of the route
  /// Who is calling (set by the access guard, server/auth/access.h): the token's user, or
  /// "local" when authentication is off. Every created record's created_by.
  std::string user = "local";
  /// The caller's role (admin when authentication is off).
  Role role = Role::kAdmin;

  /// The value of a query parameter, or nullopt.
  std::optional<std::string> query_value(const std::string& name) const;
  /// A header (name lower-case), or nullopt.
  std::optional<std::string> header(const std::string& name) const;
  /// A path parameter parsed as a positive integer id.
  /// @throws ApiError 404 if it is not one (an id that cannot exist names no resource).
  std::int64_t path_id(const std::string& name) const;
  /// True if the Accept header prefers `mime` (or ?format= names it).
  bool accepts(const std::string& mime) const;
};

/// An HTTP response from a handler.
struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;

  static Response json(int status, std::string body);
  static Response html(int status, std::string body);
  static Response png(std::string bytes);
  static Response text(int status, std::string content_type, std::string body);
};

}  // namespace fftune::server
