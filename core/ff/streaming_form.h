#pragma once
/// @file
/// The streaming form of a feedforward controller: what a real-time target runs, one sample at a
/// time, and what FeedforwardController::feedforward computes (so the two agree to rounding).
///
/// At step i the target gives the planned position, velocity, acceleration, jerk and snap of
/// sample i, d_0(i) … d_4(i) (trajectory/reference.h: forward differences, the last sample of
/// each held after the end of the reference), and receives u_ff(i − P), P = `preview` samples
/// late: a controller with preview (ΔF's z^d with d > 0, a model inverse's z^p) needs the planned
/// trajectory P samples ahead. Everything starts from zero state at i = 0; what the steps i < P
/// return is u_ff before sample 0 (the preview's anticipation of the reference's first samples:
/// 0 if the reference is at rest over its first P samples), which feedforward() leaves out.
///
/// u_ff(i − P) = Σ_paths  FIR( SOS( d_input(i − delay) ) ),
/// each path a delay line, a gain with second-order sections (core/lti/sos.h), and an FIR:
///  - basis (planned):   one path per term, input = the term's order, delay P, gain θ_t;
///  - iv_basis:          the same with delay P + order (ψ_t(z^{-1}) r = z^{-t} d^{(t)});
///  - ΔF = z^d B/A:      input snap or acceleration, delay P − d, sections of B/A;
///  - mdi:               input position, sections of G₀, FIR θ_1 … θ_n;
///  - zpetc/zmetc/nmpzitc (z^p G): input position, delay P − p, sections of G;
///  - ilc_signal:        no paths; a table, u_ff(i) = table(min(i, N − 1)) (the last value held).
/// P is the largest preview of the parts (ΔF's d if positive, a model inverse's p), else 0.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/ff/controller.h"
#include "core/lti/sos.h"

namespace fftune {

struct StreamingPath {
  std::string role;      ///< "basis", "deltaf", "mdi", or the model inverse's kind
  int input = 0;         ///< the derivative that drives it: 0 position … 4 snap
  int delay = 0;         ///< samples, ≥ 0, before the filter
  SosFilter filter;      ///< gain · z^{-filter.delay} · sections
  Eigen::VectorXd fir;   ///< taps h_0 … h_L after the filter (empty: none)
  BasisTerm term = BasisTerm::kPosition;  ///< for role "basis": which term
  /// max |H_sections − H| / |H| (pointwise) over DC and 256 log-spaced frequencies from 1e-6
  /// of the sample rate to Nyquist, H the realization FeedforwardController::feedforward runs
  /// (the MDI part's G₀, a model inverse's G in state space): the sections come from the
  /// factored form, which is for display and only approximate for a badly scaled model. 0 for
  /// basis and ΔF (their sections are exact factorizations of the polynomials the controller runs).
  double form_error = 0.0;
};

struct StreamingFeedforward {
  std::string kind;
  double sample_time_s = 1.0;
  int preview = 0;  ///< P
  std::vector<StreamingPath> paths;
  std::optional<Eigen::VectorXd> table;  ///< ilc_signal only
  /// True if every path's sections are stable (a table is).
  bool is_stable() const;
  /// The largest form_error of the paths.
  double form_error() const;
};

/// @throws InvalidArgument("deltaf" | "causal") if a part's polynomials do not convert (not finite).
StreamingFeedforward streaming_form(const FeedforwardController& controller);

/// u_ff(0 … N−1) as the streaming filter computes it when fed the reference sample by sample for
/// i = 0 … N − 1 + P, the last sample of every derivative held after the end; for a table, the
/// table (of the reference's length: the caller checks).
/// @throws InvalidArgument("reference") for more than one channel.
Eigen::VectorXd run_streaming(const StreamingFeedforward& form, const Reference& reference);

}  // namespace fftune
