#pragma once
/// @file
/// A feedforward controller in the forms a rig takes it (GET /api/v1/controllers/{id}/export):
///  - C: one self-contained C99 file, the streaming form (core/ff/streaming_form.h) as constant
///    tables and one generic step function — no allocation, no library calls, no includes;
///  - MATLAB: a .mat file (v5) of flat variables: the sample time, the basis terms and
///    coefficients with units, ΔF's b, a, d, and every path as num/den (ascending powers of
///    z^{-1}, MATLAB's filter(num, den, x)) and second-order sections;
///  - JSON: the streaming form (second-order sections, preview) for the controller's JSON.
///
/// The C file performs the operations of run_streaming in the same order (the coefficients printed
/// with 17 significant digits, which C reads back to the same doubles), so it reproduces
/// FeedforwardController::feedforward — POST /api/v1/controllers/{id}/feedforward — to rounding.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "core/ff/controller.h"
#include "core/ff/streaming_form.h"

namespace fftune::server::io {

/// What the files say about where the controller comes from.
struct ExportInfo {
  std::int64_t controller_id = 0;
  std::string name;
  std::string axis_name;
  std::string input_unit = "N";
  std::string output_unit = "m";
  std::string generator = "fftuned";
};

/// The controller has no streaming form a target could run (a pole of a model inverse's causal
/// part on or outside the unit circle). what() says why, in the user's words.
class ExportRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Above this StreamingFeedforward::form_error the sections are not the controller.
inline constexpr double kMaxFormError = 1e-6;
/// The streaming form, checked: @throws ExportRefused if a path is unstable, or its sections
/// reproduce the controller only to more than kMaxFormError (a badly scaled model's zpk).
StreamingFeedforward exportable_form(const FeedforwardController& controller);

/// The C99 file. @throws ExportRefused as exportable_form().
std::string controller_c_source(const FeedforwardController& controller, const ExportInfo& info);

/// The .mat file (v5, compressed when matio has zlib). @throws MatError kSystem.
std::string controller_mat_file(const FeedforwardController& controller, const ExportInfo& info);

/// {"preview", "sample_time", "stable", "section_form", "output", "paths": [{"role", "term"?,
///  "input", "delay", "gain", "gain_unit", "section_delay", "sections": [[b0, b1, b2, 1, a1, a2]…],
///  "fir"}], "table"?}: what the C file runs.
nlohmann::json streaming_form_json(const FeedforwardController& controller, const ExportInfo& info);

}  // namespace fftune::server::io
