#include "server/http/router.h"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "server/http/problem.h"
#include "server/http/utf8.h"

namespace fftune::server {
namespace {

bool match(const std::vector<std::string>& pattern, const std::vector<std::string>& path,
           std::map<std::string, std::string>& params) {
  if (pattern.size() != path.size()) return false;
  std::map<std::string, std::string> found;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const std::string& p = pattern[i];
    if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
      found[p.substr(1, p.size() - 2)] = path[i];
    } else if (p != path[i]) {
      return false;
    }
  }
  params = std::move(found);
  return true;
}

void log_internal(const std::string& message) { spdlog::error("internal error: {}", message); }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Why one raw segment (between two '/') is not canonical, or "".
std::string segment_problem(std::string_view raw) {
  if (raw.empty()) return "it has an empty segment (//, or a trailing /)";
  std::string decoded;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(raw[i]);
    if (c == '%') {
      if (i + 2 >= raw.size()) return "it has a % not followed by two hex digits";
      const int h = hex_value(raw[i + 1]), l = hex_value(raw[i + 2]);
      if (h < 0 || l < 0) return "it has a % not followed by two hex digits";
      const unsigned char d = static_cast<unsigned char>(h * 16 + l);
      if (d == '/') return "it has a percent-encoded / (%2F)";
      if (d == '\\') return "it has a percent-encoded \\ (%5C)";
      if (d < 0x20 || d == 0x7f) return "it has a percent-encoded control character (%" + std::string(raw.substr(i + 1, 2)) + ")";
      decoded.push_back(static_cast<char>(d));
      i += 2;
    } else if (c < 0x20 || c == 0x7f || c == ' ') {
      return "it has a control character or space";
    } else if (c == '\\') {
      return "it has a \\";
    } else {
      decoded.push_back(static_cast<char>(c));
    }
  }
  if (decoded == "." || decoded == "..") return "it has a " + decoded + " segment";
  if (!is_valid_utf8(decoded)) return "it is not valid UTF-8 once percent-decoded";
  return "";
}

}  // namespace

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = path.find('/', start);
    const std::string segment = path.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!segment.empty()) out.push_back(segment);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::optional<std::string> non_canonical_path(std::string_view raw_path) {
  if (raw_path.empty() || raw_path.front() != '/') return "it does not start with /";
  if (raw_path == "/") return std::nullopt;
  std::size_t start = 1;
  for (;;) {
    const std::size_t end = raw_path.find('/', start);
    const std::string_view segment = raw_path.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (std::string why = segment_problem(segment); !why.empty()) return why;
    if (end == std::string_view::npos) return std::nullopt;
    start = end + 1;
  }
}

void Router::add(std::string method, std::string pattern, std::string summary, Handler handler, BodyLimit body) {
  if (const auto why = non_canonical_path(pattern)) throw std::logic_error("route pattern " + pattern + " is not canonical: " + *why);
  for (const Route& r : routes_) {
    if (r.method == method && r.pattern == pattern) throw std::logic_error("duplicate route " + method + " " + pattern);
  }
  std::vector<std::string> segments = split_path(pattern);
  routes_.push_back({std::move(method), std::move(pattern), std::move(summary), std::move(handler), body, std::move(segments)});
}

Admission Router::admit(Request& request) const {
  Admission out;
  const bool head = request.method == "HEAD";
  const auto refuse = [&](Response r) {
    if (head) r.body.clear();  // HEAD answers have no body, refusals included (found by fuzz_router)
    out.refusal = std::move(r);
    return out;
  };
  const std::string& raw = request.raw_path.empty() ? request.path : request.raw_path;
  if (const auto why = non_canonical_path(raw)) {
    return refuse(problem(400, "Bad Request",
                          "the path " + raw.substr(0, 512) + " is not canonical: " + *why +
                              " (fftune's paths have no empty, . or .. segments, no trailing / and no encoded / or \\)"));
  }
  const std::string method = head ? "GET" : request.method;
  const std::vector<std::string> path = split_path(request.path);
  std::string allowed;
  for (const Route& route : routes_) {
    std::map<std::string, std::string> params;
    if (!match(route.segments, path, params)) continue;
    if (route.method != method) {
      allowed += (allowed.empty() ? "" : ", ") + route.method;
      continue;
    }
    request.path_params = std::move(params);
    if (guard_) {
      std::optional<Response> refused;
      try {
        refused = guard_(request, route);
      } catch (...) {
        refused = problem_from_current_exception(&log_internal);
      }
      if (refused) return refuse(std::move(*refused));
    }
    out.route = &route;
    return out;
  }
  Response r = allowed.empty() ? problem(404, "Not Found", "no endpoint " + request.path.substr(0, 512))
                               : problem(405, "Method Not Allowed",
                                         request.method + " is not allowed on " + request.path.substr(0, 512) + "; allowed: " + allowed);
  if (!allowed.empty()) r.headers["Allow"] = allowed;
  return refuse(std::move(r));
}

Response Router::run(const Route& route, Request request) const {
  const bool head = request.method == "HEAD";
  Response response;
  try {
    response = route.handler(request);
  } catch (...) {
    response = problem_from_current_exception(&log_internal);
  }
  if (head) {
    response.headers["Content-Length"] = std::to_string(response.body.size());
    response.body.clear();
  }
  return response;
}

Response Router::dispatch(Request request) const {
  Admission admission = admit(request);
  if (admission.refusal) return std::move(*admission.refusal);
  return run(*admission.route, std::move(request));
}

}  // namespace fftune::server
