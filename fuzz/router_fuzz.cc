// libFuzzer target: the request router (server/http/router.h) and the request accessors
// (server/http/request.h) on arbitrary requests. The input is read as an HTTP request after
// cpp-httplib has taken it apart: "METHOD TARGET" on the first line, "Name: value" header lines,
// an empty line, the body; TARGET's query is split at & and = without percent-decoding (the
// router sees decoded values, which may hold any byte, as these do). The router holds every
// (method, pattern) of fftuned's API (server/api/*.cc, in the same order, so that overlapping
// patterns such as /reports/axes/{id} and /reports/{kind}/{id} are tried as there); the
// handlers do what the real ones do with a request before they reach the database: path ids,
// query values, Accept, JSON bodies. A guard stands where the access guard does.
//
// Expected: a response with a 2xx or 4xx status; problem+json bodies that are JSON and carry
// that status; no body for HEAD; Allow on a 405. A finding: an exception out of dispatch (it is
// documented never to throw), a 5xx, a crash, a sanitizer report.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "server/http/problem.h"
#include "server/http/router.h"
#include "server/json/json_util.h"

namespace {

using fftune::fuzz::finding;
using namespace fftune::server;

const char* const kRoutes[][2] = {
    {"GET", "/"}, {"GET", "/api/v1/health"}, {"GET", "/api/v1/me"}, {"GET", "/api/v1/openapi.json"}, {"GET", "/openapi.json"},
    {"GET", "/api/v1/presets"}, {"GET", "/api/v1/axes"}, {"POST", "/api/v1/axes"}, {"GET", "/api/v1/axes/{id}"},
    {"PATCH", "/api/v1/axes/{id}"}, {"DELETE", "/api/v1/axes/{id}"}, {"GET", "/api/v1/axes/{id}/trials"},
    {"POST", "/api/v1/axes/{id}/trials"}, {"POST", "/api/v1/axes/{id}/simulate"}, {"GET", "/api/v1/axes/{id}/plots/{name}"},
    {"GET", "/api/v1/axes/{id}/controllers"}, {"GET", "/api/v1/axes/{id}/evaluations"}, {"GET", "/api/v1/axes/{id}/ilc-sessions"},
    {"POST", "/api/v1/axes/{id}/ilc-sessions"}, {"GET", "/api/v1/axes/{id}/tuning-sessions"},
    {"POST", "/api/v1/axes/{id}/tuning-sessions"}, {"GET", "/api/v1/trials/{id}"}, {"GET", "/api/v1/trials/{id}/signals"},
    {"GET", "/api/v1/trials/{id}/plots/{name}"}, {"GET", "/api/v1/references"}, {"POST", "/api/v1/references"},
    {"GET", "/api/v1/references/{id}"}, {"GET", "/api/v1/references/{id}/signals"}, {"GET", "/api/v1/jobs"},
    {"POST", "/api/v1/jobs"}, {"GET", "/api/v1/jobs/kinds"}, {"GET", "/api/v1/jobs/{id}"}, {"POST", "/api/v1/jobs/{id}/cancel"},
    {"GET", "/api/v1/jobs/{id}/plots/{name}"}, {"GET", "/api/v1/jobs/{id}/signals/{name}"}, {"GET", "/api/v1/controllers/{id}"},
    {"GET", "/api/v1/controllers/{id}/plots/{name}"}, {"POST", "/api/v1/controllers/{id}/feedforward"},
    {"GET", "/api/v1/ilc-sessions/{id}"}, {"GET", "/api/v1/ilc-sessions/{id}/feedforward"}, {"POST", "/api/v1/ilc-sessions/{id}/run"},
    {"POST", "/api/v1/ilc-sessions/{id}/stop"}, {"POST", "/api/v1/ilc-sessions/{id}/trials"},
    {"GET", "/api/v1/ilc-sessions/{id}/plots/{name}"}, {"GET", "/api/v1/tuning-sessions/{id}"},
    {"GET", "/api/v1/tuning-sessions/{id}/feedforward"}, {"POST", "/api/v1/tuning-sessions/{id}/run"},
    {"POST", "/api/v1/tuning-sessions/{id}/stop"}, {"POST", "/api/v1/tuning-sessions/{id}/trials"},
    {"POST", "/api/v1/tuning-sessions/{id}/controller"}, {"GET", "/api/v1/tuning-sessions/{id}/plots/{name}"},
    {"GET", "/api/v1/compare"}, {"GET", "/api/v1/compare/errors"}, {"GET", "/api/v1/compare/plots/{name}"},
    {"GET", "/api/v1/tokens"}, {"POST", "/api/v1/tokens"}, {"DELETE", "/api/v1/tokens/{key_id}"}, {"GET", "/login"},
    {"POST", "/login"}, {"POST", "/logout"}, {"GET", "/reports"}, {"GET", "/reports/compare"}, {"GET", "/reports/axes/{id}"},
    {"GET", "/reports/controllers/{id}"}, {"GET", "/reports/ilc-sessions/{id}"}, {"GET", "/reports/jobs/{id}"},
    {"GET", "/reports/tuning-sessions/{id}"}, {"GET", "/reports/{page}"}, {"GET", "/reports/{kind}/{id}"},
    {"GET", "/reports/{kind}/{id}/{more}"},
};

/// What the real handlers do with a request before the database: ids, names, query, body.
Response handle(const Request& req) {
  if (req.path_params.count("id")) (void)req.path_id("id");
  if (const auto it = req.path_params.find("name"); it != req.path_params.end()) {
    static const std::set<std::string> names = {"error", "bode", "nyquist", "e", "u_ff"};
    if (!names.count(it->second)) throw ApiError::not_found("no plot or signal '" + it->second + "'");
  }
  if (const auto limit = req.query_value("limit")) {
    std::size_t used = 0;
    long n = 0;
    try {
      n = std::stol(*limit, &used);
    } catch (const std::logic_error&) {
      throw ApiError::bad_request("must be an integer", "limit");
    }
    if (used != limit->size() || n < 1 || n > 1000) throw ApiError::bad_request("must be an integer in 1..1000", "limit");
  }
  const bool csv = req.accepts("text/csv"), mat = req.accepts("application/x-matlab-data");
  if (req.method == "POST" || req.method == "PATCH") {
    const auto type = req.header("content-type");
    if (!type || type->find("json") != std::string::npos) {
      const Json body = parse_object(req.body);
      (void)optional_integer(body, "reference_id", "", 1, std::int64_t{1} << 62);
      (void)optional_string(body, "name", "");
    } else if (type->find("csv") == std::string::npos && type->find("matlab") == std::string::npos) {
      throw ApiError(415, "Unsupported Media Type", "unknown media type " + type->substr(0, 60));
    }
    return Response::json(201, R"({"id":1})");
  }
  if (csv) return Response::text(200, "text/csv", "t,e\n0,0\n");
  if (mat) return Response::text(200, "application/x-matlab-data", std::string(128, 'M'));
  return Response::json(200, dump(Json{{"path", req.path}, {"params", req.path_params}}));
}

/// The route the guard was last asked about (the fuzzer runs on one thread).
const Route* g_guarded = nullptr;

/// Where the access guard stands: tokens in query strings refused, a malformed Authorization a 401.
std::optional<Response> guard(Request& req, const Route& route) {
  g_guarded = &route;
  if (req.query.count("access_token") || req.query.count("token")) {
    throw ApiError::bad_request("tokens are not accepted in query strings; send Authorization: Bearer", "access_token");
  }
  if (const auto auth = req.header("authorization")) {
    if (auth->rfind("Bearer ", 0) != 0 || auth->size() <= 7) {
      Response r = problem(401, "Unauthorized", "a bearer token is required");
      r.headers["WWW-Authenticate"] = "Bearer";
      return r;
    }
    req.user = auth->substr(7, 40);
    req.role = Role::kRead;
  }
  return std::nullopt;
}

const Router& router() {
  static const Router r = [] {
    Router built;
    for (const auto& [method, pattern] : kRoutes) built.add(method, pattern, "fuzzed", &handle);
    built.set_guard(&guard);
    return built;
  }();
  return r;
}

std::string_view next_line(std::string_view& text) {
  const std::size_t end = text.find('\n');
  std::string_view line = text.substr(0, end);
  text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

/// Percent-decoding as cpp-httplib does it for the path (%XX; a malformed % stays as it is).
std::string percent_decoded(std::string_view raw) {
  auto hex = [](char c) { return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1; };
  std::string out;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '%' && i + 2 < raw.size() && hex(raw[i + 1]) >= 0 && hex(raw[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex(raw[i + 1]) * 16 + hex(raw[i + 2])));
      i += 2;
    } else {
      out.push_back(raw[i]);
    }
  }
  return out;
}

/// The segments a browser or proxy would resolve the decoded path to: empty and "." segments
/// dropped, ".." removing the one before.
std::vector<std::string> resolved_segments(const std::string& decoded) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= decoded.size()) {
    const std::size_t end = decoded.find_first_of("/\\", start);
    const std::string seg = decoded.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (seg == "..") {
      if (!out.empty()) out.pop_back();
    } else if (!seg.empty() && seg != ".") {
      out.push_back(seg);
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

Request parse_request(std::string_view text) {
  Request req;
  const std::string_view first = next_line(text);
  const std::size_t space = first.find(' ');
  req.method = std::string(first.substr(0, space));
  std::string_view target = space == std::string_view::npos ? std::string_view() : first.substr(space + 1);
  const std::size_t question = target.find('?');
  req.raw_path = std::string(target.substr(0, question));
  req.path = percent_decoded(req.raw_path);
  std::string_view query = question == std::string_view::npos ? std::string_view() : target.substr(question + 1);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query.remove_prefix(amp == std::string_view::npos ? query.size() : amp + 1);
    const std::size_t eq = pair.find('=');
    req.query.emplace(std::string(pair.substr(0, eq)), eq == std::string_view::npos ? "" : std::string(pair.substr(eq + 1)));
  }
  while (!text.empty()) {
    const std::string_view line = next_line(text);
    if (line.empty()) break;
    const std::size_t colon = line.find(':');
    std::string name(line.substr(0, colon));
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    std::string_view value = colon == std::string_view::npos ? std::string_view() : line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
    req.headers[name] = std::string(value);
  }
  req.body = std::string(text);
  return req;
}

void check_response(const Request& req, const Response& r) {
  const std::string what = req.method.substr(0, 20) + " " + req.path.substr(0, 80);
  if (r.status >= 500 || r.status < 200 || (r.status >= 300 && r.status < 400)) {
    finding("status " + std::to_string(r.status) + " for " + what + ": " + r.body);
  }
  if (req.method == "HEAD" && !r.body.empty()) finding("HEAD answered with a body: " + what);
  if (r.status == 405 && (!r.headers.count("Allow") || r.headers.at("Allow").empty())) finding("405 without Allow: " + what);
  if (r.content_type == "application/problem+json" && req.method != "HEAD") {
    Json j;
    try {
      j = Json::parse(r.body);
    } catch (const Json::exception&) {
      finding("a problem body that is not JSON: " + r.body);
    }
    if (!j.is_object() || !j.contains("status") || j["status"] != r.status || !j.contains("detail")) {
      finding("a problem body without its status: " + r.body);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Request req = parse_request(std::string_view(reinterpret_cast<const char*>(data), size));
  for (const std::string& segment : split_path(req.path)) {
    if (segment.empty() || segment.find('/') != std::string::npos) finding("split_path returned the segment '" + segment + "'");
  }
  Response response;
  g_guarded = nullptr;
  Request admitted = req;
  Admission admission;
  try {
    admission = router().admit(admitted);
    response = admission.refusal ? *admission.refusal : router().run(*admission.route, admitted);
  } catch (...) {
    fftune::fuzz::unexpected_exception("Router::admit/run");
  }
  check_response(req, response);
  if (admission.route != nullptr) {
    // What is run is what the guard judged, and it is the route the path names however a
    // client, proxy or browser would resolve it: a path that resolves into /api/v1/tokens
    // (admin only) never reaches another route, and no other path reaches it.
    if (g_guarded != admission.route) finding("the guard judged another route than the one run: " + req.path.substr(0, 80));
    if (non_canonical_path(req.raw_path)) finding("a non-canonical path was admitted: " + req.raw_path.substr(0, 80));
    const std::vector<std::string> resolved = resolved_segments(req.path);
    if (resolved != split_path(req.path)) finding("an admitted path resolves to other segments than it was matched by: " + req.raw_path.substr(0, 80));
    const bool resolves_to_tokens = resolved.size() >= 3 && resolved[0] == "api" && resolved[1] == "v1" && resolved[2] == "tokens";
    if (resolves_to_tokens != admission.route->pattern.starts_with("/api/v1/tokens")) {
      finding("the path " + req.raw_path.substr(0, 80) + " ran " + admission.route->pattern);
    }
  }
  return 0;
}
