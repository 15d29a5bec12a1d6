#pragma once
// What ff_job_schemas.cc and ilc_job_schemas.cc share: the schemas are written as JSON text
// (raw literals, read like the documents they become), and a part used by several kinds is
// written once and named: {"@": "Schedule", "description": "…"} stands for the shared schema
// "Schedule" with the other keys merged over it (JSON merge patch), so a use can change its
// description or default.
#include <string_view>
#include <utility>
#include <vector>

#include "server/jobs/job_schemas.h"
#include "server/jobs/param_table.h"

#include "server/json/json_util.h"

namespace fftune::server::job_schemas_internal {

/// Parses a schema and expands every {"@": name, …} (recursively).
/// @throws std::out_of_range for an unknown name, nlohmann::json::parse_error for bad text —
///         both programming errors, met when the daemon registers its kinds.
Json schema(std::string_view text);

/// schema(text) with the fields of a typed params table merged into its properties.
template <class P>
Json schema(std::string_view text, const ParamTable<P>& table) {
  Json s = schema(text);
  s["properties"].update(table.properties());
  return s;
}

/// Kind name → the function that builds its schemas.
using SchemaTable = std::vector<std::pair<std::string_view, JobSchemas (*)()>>;
/// The feedforward kinds' (ff_job_schemas.cc) and the ILC kinds' (ilc_job_schemas.cc).
const SchemaTable& ff_schema_table();
const SchemaTable& ilc_schema_table();

}  // namespace fftune::server::job_schemas_internal
