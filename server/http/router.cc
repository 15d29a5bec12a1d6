#include "server/http/router.h"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "server/http/problem.h"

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

void Router::add(std::string method, std::string pattern, std::string summary, Handler handler) {
  for (const Route& r : routes_) {
    if (r.method == method && r.pattern == pattern) throw std::logic_error("duplicate route " + method + " " + pattern);
  }
  routes_.push_back({std::move(method), std::move(pattern), std::move(summary), std::move(handler)});
}

Response Router::dispatch(Request request) const {
  if (guard_) {
    std::optional<Response> refused;
    try {
      refused = guard_(request);
    } catch (...) {
      refused = problem_from_current_exception(&log_internal);
    }
    if (refused) {
      if (request.method == "HEAD") refused->body.clear();
      return *refused;
    }
  }
  const bool head = request.method == "HEAD";
  const std::string method = head ? "GET" : request.method;
  const std::vector<std::string> path = split_path(request.path);
  std::string allowed;
  for (const Route& route : routes_) {
    std::map<std::string, std::string> params;
    if (!match(split_path(route.pattern), path, params)) continue;
    if (route.method != method) {
      allowed += (allowed.empty() ? "" : ", ") + route.method;
      continue;
    }
    request.path_params = std::move(params);
    Response response;
    try {
      response = route.handler(request);
    } catch (...) {
      response = problem_from_current_exception(&log_internal);
    }
    if (head) response.body.clear();
    return response;
  }
  Response r = allowed.empty() ? problem(404, "Not Found", "no endpoint " + request.path)
                                : problem(405, "Method Not Allowed", request.method + " is not allowed on " + request.path + "; allowed: " + allowed);
  if (!allowed.empty()) r.headers["Allow"] = allowed;
  if (head) r.body.clear();  // HEAD answers have no body, the 404 and 405 ones included (found by fuzz_router)
  return r;
}

}  // namespace fftune::server
