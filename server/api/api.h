#pragma once
/// @file
/// Registration of the API v1 endpoints (DESIGN.md "API v1"). Each function adds one resource's
/// routes; handlers parse typed values through server/json and use only the Repository.

#include "core/ff/controller.h"
#include "server/app/app.h"
#include "server/http/router.h"

namespace fftune::server {

void register_health_api(Router& router, App& app);
/// /login, /logout, /api/v1/me and the admin's /api/v1/tokens.
void register_auth_api(Router& router, App& app);
void register_axes_api(Router& router, App& app);
void register_references_api(Router& router, App& app);
void register_trials_api(Router& router, App& app);
void register_plots_api(Router& router, App& app);
/// The job report page and the job plots (job_pages.cc), laid out by the job-view table.
void register_job_pages(Router& router, App& app);
void register_ilc_api(Router& router, App& app);
void register_jobs_api(Router& router, App& app);
void register_controllers_api(Router& router, App& app);
void register_controller_plots(Router& router, App& app);
void register_tuning_api(Router& router, App& app);
void register_history_report(Router& router, App& app);
void register_evaluations_api(Router& router, App& app);
void register_compare_api(Router& router, App& app);
void register_compare_report(Router& router, App& app);
void register_reports(Router& router, App& app);
/// HTML 404 pages for /reports/… paths no report page matches (register after every page).
void register_report_fallbacks(Router& router);
void register_ilc_reports(Router& router, App& app);
void register_ff_reports(Router& router, App& app);
/// GET /api/v1/openapi.json and /openapi.json: the OpenAPI document of every route (register anywhere: it reads the router when asked).
void register_openapi_api(Router& router, App& app);

/// All of the above.
void register_all(Router& router, App& app);

/// ?limit= (1…1000, default 50) and ?offset= (≥ 0, default 0). @throws ApiError 400.
std::pair<int, int> page_params(const Request& request);
/// An optional positive integer query parameter. @throws ApiError 400.
std::optional<std::int64_t> id_param(const Request& request, const std::string& name);
/// {"items": […], "total": n, "limit", "offset"}.
Json page_json(Json items, std::int64_t total, int limit, int offset);

}  // namespace fftune::server
