#pragma once
/// @file
/// JSON ↔ LTI models (DESIGN.md "Models in JSON"): discrete tf/zpk/ss/tf_matrix at the axis's
/// sample time, and continuous ones ("domain":"s") with an optional input delay ("delay_s")
/// approximated by Padé of "pade_order" (default 2), discretized by "discretization": "zoh",
/// "tustin" (with an optional "prewarp_hz") or "matched" (pole–zero, SISO).
/// Discrete models may carry "delay_samples": an integer input delay z^{-k}.
/// Size: a model realizes to at most InputLimits::max_model_order states before it is made
/// minimal — its polynomial degrees or state count, plus delay_samples (or, for delay_s, the
/// pade_order) per input, summed over the entries of a tf_matrix (the minimal-realization step is
/// O(n³) in that count).

#include <nlohmann/json.hpp>
#include <string>

#include "core/lti/state_space.h"
#include "server/json/json_util.h"

namespace fftune::server {

/// The discrete state-space form of a model at sample time T. Realizations are minimal.
/// @throws ApiError 400 with field = path of the offending part (e.g. "plant.den", "plant.A",
///         "feedback.entries[1][0].poles[2]").
StateSpace model_from_json(const Json& model, double sample_time_s, const std::string& path, const InputLimits& limits);

/// A new axis definition (POST, or the fields a PATCH brings) made explicit before it is parsed
/// and stored: each model's fields must be its type's (400 naming an unknown one), and an
/// s-domain model without "discretization" gets its default written in — "tustin" for the
/// feedback controller, "zoh" for a plant (which is driven through a hold). A stored definition
/// is never rewritten: read without the field, an s-domain model is ZOH, as it always was.
void normalize_model_definitions(Json& def);

/// A matrix as rows of numbers, [[a₁₁, a₁₂, …], …]: the "ss" form's A, B, C and D.
Json matrix_to_json(const Eigen::MatrixXd& M);

/// A display form: SISO → {"type":"zpk", zeros, poles, gain} together with "tf" {num, den};
/// MIMO → {"type":"ss", A, B, C, D}. Discrete, with "sample_time".
Json model_to_json(const StateSpace& sys);
/// Roots as [[re, im], …] (a real number is accepted for a real root).
/// @throws ApiError 400 naming the path for a malformed entry or more than max_model_order.
Eigen::VectorXcd roots_from_json(const Json& value, const std::string& path, const InputLimits& limits);
Json roots_to_json(const Eigen::VectorXcd& roots);

}  // namespace fftune::server
