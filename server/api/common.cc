#include <charconv>

#include "server/api/api.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

std::optional<std::int64_t> parse_int(const std::string& s) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

std::pair<int, int> page_params(const Request& request) {
  int limit = 50, offset = 0;
  if (auto l = request.query_value("limit")) {
    const auto v = parse_int(*l);
    if (!v || *v < 1 || *v > 1000) throw ApiError::bad_request("limit must be an integer between 1 and 1000", "limit");
    limit = static_cast<int>(*v);
  }
  if (auto o = request.query_value("offset")) {
    const auto v = parse_int(*o);
    if (!v || *v < 0 || *v > (1 << 30)) throw ApiError::bad_request("offset must be an integer >= 0", "offset");
    offset = static_cast<int>(*v);
  }
  return {limit, offset};
}

std::optional<std::int64_t> id_param(const Request& request, const std::string& name) {
  const auto s = request.query_value(name);
  if (!s) return std::nullopt;
  const auto v = parse_int(*s);
  if (!v || *v <= 0) throw ApiError::bad_request(name + " must be a positive integer id", name);
  return v;
}

Json page_json(Json items, std::int64_t total, int limit, int offset) {
  return {{"items", std::move(items)}, {"total", total}, {"limit", limit}, {"offset", offset}};
}

void register_all(Router& router, App& app) {
  register_health_api(router, app);
  register_auth_api(router, app);
  register_axes_api(router, app);
  register_references_api(router, app);
  register_trials_api(router, app);
  register_plots_api(router, app);
  register_job_pages(router, app);
  register_ilc_api(router, app);
  register_jobs_api(router, app);
  register_controllers_api(router, app);
  register_controller_plots(router, app);
  register_tuning_api(router, app);
  register_evaluations_api(router, app);
  register_compare_api(router, app);
  register_compare_report(router, app);
  register_history_report(router, app);
  register_reports(router, app);
  register_ilc_reports(router, app);
  register_ff_reports(router, app);
  register_openapi_api(router, app);
  register_report_fallbacks(router);  // last: only what no page above matched
}

}  // namespace fftune::server
