#pragma once
/// @file
/// The names of the core's choice enums as fftune's JSON, schemas, stored definitions and
/// reports spell them: one NameTable each (name_table.h). A name a table lacks is an error to
/// whoever reads it (a 400 for a request, a 500 for a stored record), never a default.
#include "core/ff/deltaf.h"
#include "core/ff/iv_tuning.h"
#include "core/ff/mdi.h"
#include "core/ff/procedures.h"
#include "core/ilc/learner.h"
#include "core/ilc/procedures.h"
#include "server/http/problem.h"
#include "server/json/json_util.h"
#include "server/json/name_table.h"

namespace fftune::server::names {

/// instrumental_variable, least_squares (and their short forms iv, ls: accepted, never written).
const NameTable<BasisEstimator>& estimators();
/// shifted, literal.
const NameTable<MdiStructure>& mdi_structures();
/// minimum, first_flat.
const NameTable<DeltaFSelection>& deltaf_selections();
/// snap, acceleration: the planned derivative ΔF filters.
const NameTable<DeltaFInput>& deltaf_inputs();
/// exclude, reflect.
const NameTable<UnstableCandidates>& unstable_candidates();
/// reference, step.
const NameTable<SearchExcitation>& search_excitations();

/// waiting_for_trial, converged, diverged, stopped: what a learner is. A stored session may also
/// be "running" (a job is learning on it): ilc_json.h ilc_status_from_string says what that is.
const NameTable<IlcStatus>& ilc_statuses();
/// model_inversion, tc_inversion, noilc.
const NameTable<IlcAlgorithm>& ilc_algorithms();

/// The enum value the optional string field `key` of `object` names, `fallback` when it is absent.
/// @throws ApiError 400 naming "path.key" (not a string, or not a name of `table`).
template <class E>
E name_from(const NameTable<E>& table, const Json& object, const std::string& key, E fallback, const std::string& path = "params") {
  const auto given = optional_string(object, key, path, 64);
  if (!given) return fallback;
  const auto e = table.find(*given);
  if (!e) throw ApiError::bad_request("must be " + table.joined() + "; got \"" + *given + "\"", join_path(path, key));
  return *e;
}

}  // namespace fftune::server::names
