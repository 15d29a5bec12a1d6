#pragma once
// What ff_job_schemas.cc and ilc_job_schemas.cc share: the schemas are written as JSON text
// (raw literals, read like the documents they become), and a part used by several kinds is
// written once and named: {"@": "Schedule", "description": "…"} stands for the shared schema
// "Schedule" with the other keys merged over it (JSON merge patch), so a use can change its
// description or default.
#include <string_view>

#include "server/json/json_util.h"

namespace fftune::server::job_schemas_internal {

/// Parses a schema and expands every {"@": name, …} (recursively).
/// @throws std::out_of_range for an unknown name, nlohmann::json::parse_error for bad text —
///         both programming errors, met when the daemon registers its kinds.
Json schema(std::string_view text);

}  // namespace fftune::server::job_schemas_internal
