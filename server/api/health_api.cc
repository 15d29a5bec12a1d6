#include "server/api/api.h"

namespace fftune::server {

void register_health_api(Router& router, App& app) {
  router.get("/api/v1/health", "liveness, version and storage backend", [&app](const Request&) {
    return Response::json(200, dump({{"status", "ok"},
                                     {"version", app.version},
                                     {"storage", app.repo.backend()},
                                     {"schema_version", app.repo.schema_version()}}));
  });
}

}  // namespace fftune::server
