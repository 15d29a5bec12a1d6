#pragma once
/// @file
/// The one error envelope of the API: application/problem+json
///   {"type","title","status","detail","field"}
/// with `field` the JSON path of the offending input (DESIGN.md "API v1").

#include <cstddef>
#include <stdexcept>
#include <string>

#include "server/http/request.h"

namespace fftune::server {

/// A client-visible error with an HTTP status. Thrown by handlers and mappings; the router
/// turns it (and core/storage errors) into a problem response.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string title, std::string detail, std::string field = "")
      : std::runtime_error(detail), status_(status), title_(std::move(title)), detail_(std::move(detail)), field_(std::move(field)) {}
  int status() const noexcept { return status_; }
  /// The whole detail (what() stops at a NUL a client put into a value: "%00" in a query).
  const std::string& detail() const noexcept { return detail_; }
  const std::string& title() const noexcept { return title_; }
  const std::string& field() const noexcept { return field_; }

  static ApiError bad_request(std::string detail, std::string field = "") {
    return ApiError(400, "Bad Request", std::move(detail), std::move(field));
  }
  static ApiError not_found(std::string detail) { return ApiError(404, "Not Found", std::move(detail)); }
  static ApiError conflict(std::string detail) { return ApiError(409, "Conflict", std::move(detail)); }
  static ApiError unprocessable(std::string detail, std::string field = "") {
    return ApiError(422, "Unprocessable Entity", std::move(detail), std::move(field));
  }

 private:
  int status_;
  std::string title_;
  std::string detail_;
  std::string field_;
};

/// The problem+json response for a status, title, detail and field. A detail or field longer
/// than kMaxProblemText is cut there (with "…"): an error names what is wrong without echoing a
/// client's megabytes back (a 10 MB number was answered whole).
inline constexpr std::size_t kMaxProblemText = 1000;
Response problem(int status, const std::string& title, const std::string& detail, const std::string& field = "");

/// Maps any exception escaping a handler to a problem response (ApiError, core InvalidArgument
/// → 400 with the field, JSON parse errors → 400, StorageError → 503/409/507/500, anything else
/// → 500 without internals). `log_internal` is called with the message of 5xx errors.
Response problem_from_current_exception(void (*log_internal)(const std::string&));

}  // namespace fftune::server
