#include "server/http/request.h"

#include <algorithm>
#include <charconv>

#include "server/http/problem.h"

namespace fftune::server {

std::optional<std::string> Request::query_value(const std::string& name) const {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> Request::header(const std::string& name) const {
  const auto it = headers.find(name);
  if (it == headers.end()) return std::nullopt;
  return it->second;
}

std::int64_t Request::path_id(const std::string& name) const {
  const auto it = path_params.find(name);
  const std::string value = it == path_params.end() ? "" : it->second;
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), id);
  if (ec != std::errc() || end != value.data() + value.size() || id <= 0) {
    throw ApiError::not_found("no resource with id '" + value + "' (ids are positive integers)");
  }
  return id;
}

bool Request::accepts(const std::string& mime) const {
  if (const auto format = query_value("format")) {
    const auto slash = mime.find('/');
    return *format == mime.substr(slash + 1) || *format == mime;
  }
  const auto accept = header("accept");
  return accept && accept->find(mime) != std::string::npos;
}

Response Response::json(int status, std::string body) {
  Response r;
  r.status = status;
  r.body = std::move(body);
  return r;
}

Response Response::html(int status, std::string body) {
  Response r;
  r.status = status;
  r.content_type = "text/html; charset=utf-8";
  r.body = std::move(body);
  return r;
}

Response Response::png(std::string bytes) {
  Response r;
  r.content_type = "image/png";
  r.body = std::move(bytes);
  return r;
}

Response Response::text(int status, std::string content_type, std::string body) {
  Response r;
  r.status = status;
  r.content_type = std::move(content_type);
  r.body = std::move(body);
  return r;
}

}  // namespace fftune::server
