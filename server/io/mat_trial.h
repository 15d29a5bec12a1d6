#pragma once
/// @file
/// Trials and job signals as MATLAB .mat files (docs/api.md "MATLAB .mat files").
///
/// Upload convention: one variable per signal, named as the trial's signals are (r, y, e, u_ff,
/// u_fb; e required), each a real numeric array (double, single or integer; converted to double)
/// of N×1 or 1×N for one channel, N×channels for several; optional scalar `Ts` (else `dt`) that
/// must equal the axis's sample time, optional time vector `t` that must step by it. Every other
/// variable is ignored. `?map=e:err_x,y:pos_x` names the variable of a signal (also `t` and `Ts`);
/// a variable named in the map is used only for what the map says.
///
/// Download: v5, zlib-compressed; one N×channels double per signal, `t` (N×1), `Ts`, and the
/// record's identity as scalars and char rows.

#include <string>
#include <string_view>
#include <vector>

#include "core/signal/signal.h"
#include "server/http/request.h"
#include "server/json/trial_json.h"
#include "storage/records.h"

namespace fftune::server {

/// Which variable holds which signal: signal (r, y, e, u_ff, u_fb, t, Ts) → variable name.
struct MatVariableMap {
  std::map<std::string, std::string> variables;
};

/// Parses the `map` query parameters ("e:err_x,y:pos_x"; several parameters are merged).
/// @throws ApiError 400 (field "map") for an unknown signal, a name MATLAB would not accept, a
///   signal or a variable given twice.
MatVariableMap parse_mat_map(const std::vector<std::string>& parameters);
/// The ?map= parameters of a request, parsed (parse_mat_map). @throws ApiError 400 (field "map").
MatVariableMap mat_map_of(const Request& request);

/// A trial from the bytes of a .mat file, by the convention above, completed and checked as
/// every upload is (trial_from_upload_signals). Nothing is stored here.
/// @throws ApiError 400 naming the variable (field "mat.<variable>"; "mat" for the file as a
///   whole): not a .mat file, truncated or corrupt, a variable missing (the text lists the
///   file's variables), of the wrong class, shape or length, non-finite values, a sample time
///   other than the axis's; 415 for v7.3 when matio has no HDF5.
storage::NewTrial trial_from_mat(std::string_view bytes, const TrialContext& context, const MatVariableMap& map,
                                 const Json& applied);

/// The trial as a v5 .mat file: its signals, t, Ts, trial_id, axis_id, axis_name, reference_id
/// (0×0 when none), source, created_at, created_by.
std::string trial_to_mat(const storage::TrialRecord& trial, const std::string& axis_name);

/// One job result signal as a v5 .mat file: the signal under its name made a MATLAB name
/// (io::mat_variable_name), t, Ts, job_id, job_kind, signal_name (the name as the API spells it).
std::string job_signal_to_mat(const storage::JobRecord& job, const std::string& name, const Signal& signal);

}  // namespace fftune::server
