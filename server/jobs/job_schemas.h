#pragma once
/// @file
/// The JSON Schemas of the job kinds: what `params` a kind accepts (types, ranges, enums, units,
/// defaults, required fields — as its validate and run code read them) and what its run puts
/// into the job's `result` (with the names of its result signals and plots). They are the one
/// description of a kind: JobKind carries them, GET /api/v1/jobs/kinds serves them, and the
/// OpenAPI document (server/api/openapi_api.cc) assembles POST /api/v1/jobs and the Job schema
/// from them.
///
/// The subset of JSON Schema used (2020-12, as OpenAPI 3.1 takes it): type (a name or a list of
/// names), properties, required, additionalProperties, items, minItems, maxItems, uniqueItems,
/// enum, const, minimum, maximum, exclusiveMinimum, anyOf, oneOf, allOf; annotations
/// description, default, examples, title; and "x-signals": [{"name", "description"}] on a result
/// schema — the job's stored signals (GET /api/v1/jobs/{id}/signals/{name}), "{…}" in a name
/// standing for a part that varies (a channel, a stage). tests/server/json_schema_check.h is the
/// oracle that checks real results against these.
///
/// Params are closed: close_object_schemas() gives every object schema with "properties" an
/// "additionalProperties": false (when it says nothing else), and JobRunner::submit refuses a
/// params field the schema does not describe with a 400 naming it (first_unknown_field) — a
/// misspelt "term" once ran the default fit and reported success. Result schemas are closed as
/// written: a result field that is not described is a test failure.

#include <map>
#include <optional>
#include <string>

#include "server/json/json_util.h"

namespace fftune::server {

struct JobSchemas {
  Json params;  ///< JSON Schema of the job's params
  Json result;  ///< JSON Schema of the job's result (JobOutput::result)
};

/// The schemas of the job kind `kind` (ff_job_schemas.cc: pipeline, ff_fit, deltaf_search,
/// evaluate, iv_tuning, mdi_ilc, compare, tuning_run; ilc_job_schemas.cc: ilc_run,
/// q_bandwidth_search, wvtf, ltv_q_tuning, noilc); empty for another name.
std::optional<JobSchemas> find_job_schemas(std::string_view kind);

/// As find_job_schemas. @throws std::out_of_range for a name that is no job kind.
JobSchemas job_schemas(std::string_view kind);

/// Sets "additionalProperties": false on every object schema within `schema` that lists
/// "properties" and says nothing about additional ones (a map, such as coefficients by term,
/// says {"additionalProperties": {…}} and stays open).
void close_object_schemas(Json& schema);

/// The JSON path of the first field of `value` that `schema` does not describe — a key of an
/// object whose schema is closed and lists neither it in "properties" nor in those of its
/// anyOf/oneOf/allOf branches — with the names it does list; nullopt when there is none. A
/// property marked "readOnly": true (set by the daemon when it stores the params, e.g. ilc_run's
/// until_iteration) counts as unknown in a client's params unless `stored`.
struct UnknownField {
  std::string path;
  std::string known;       ///< "a, b, c"
  bool read_only = false;  ///< the field is the daemon's to set
};
std::optional<UnknownField> first_unknown_field(const Json& value, const Json& schema, const std::string& path, bool stored = false);

/// The schemas the kinds share that are API types of their own as well (TuningSession,
/// Schedule, BasisTerms, QGaussianLtv, DeltaFSearch, …), by name. The OpenAPI document publishes
/// them under #/components/schemas/<name>, so that they are written once, here.
const std::map<std::string, Json>& shared_job_schemas();

}  // namespace fftune::server
