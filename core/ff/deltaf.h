#pragma once
/// @file
/// The extra compensator of seed 000 sec. V-B and VII:
///   ΔF(z) = z^d B(z)/A(z) = z^d (b_0 + b_1 z^{-1} + … + b_m z^{-m}) / (1 + a_1 z^{-1} + … + a_n z^{-n})
/// (eq. 16), driven by the planned snap (default) or acceleration of the reference and fitted so
/// that its output approximates a (residual) ILC signal, and the exhaustive search over
/// (d, m, n) that picks its structure.
///
/// The fit is the equation-error (prediction-error) least squares of sec. V-B: for samples
/// i = 0 … N−1, with t the target (ILC signal) and x the input, both zero outside [0, N),
///   t(i) = −Σ_{k=1}^{n} a_k t(i−k) + Σ_{k=0}^{m} b_k x(i+d−k) + ε(i).
/// That criterion is not what the controller will do on the rig: there ΔF runs on x alone, and
/// its output ŷ = z^d B/A x (zero initial state) is compared with t — the output (simulation)
/// error. The smallest equation error belongs to the largest model and is often unstable (a pole
/// mirroring a non-minimum-phase zero of the loop), so the search ranks the *stable* candidates
/// by output error (rule stated in DeltaFSearchResult::selection_rule).
///
/// Assumptions: SISO; t and x of equal length and sample time; x the derivative the controller
/// will be driven with (same alignment); d may be negative (a delay) but |d| < N/4.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>
#include "core/signal/signal.h"

namespace fftune {

/// The derivative of the reference that drives ΔF (seed 000 sec. VII-A).
enum class DeltaFInput { kSnap, kAcceleration };

/// What to do with candidates whose A(z) has roots on or outside the unit circle.
enum class UnstableCandidates {
  kExclude,       ///< not ranked (default)
  kReflectPoles,  ///< poles p with |p| ≥ 1 replaced by 1/p̄ (0.999·p/|p| on the circle), A
                  ///< rescaled to keep A(1) — the magnitude-preserving stabilization of sec.
                  ///< VII-C in the style of ZMETC; ranked by the output error of the stabilized
                  ///< filter and marked `stabilized`
};

/// A fitted ΔF.
struct DeltaFModel {
  int d = 0;
  Eigen::VectorXd b;  ///< b_0 … b_m, in target units per input unit
  Eigen::VectorXd a;  ///< 1, a_1 … a_n
  DeltaFInput input = DeltaFInput::kSnap;
  bool stabilized = false;
  double sample_time_s = 1.0;

  int m() const { return static_cast<int>(b.size()) - 1; }
  int n() const { return static_cast<int>(a.size()) - 1; }
  /// ŷ = z^d B/A x: causal filtering (zero initial state) then the forward shift by d (zero
  /// beyond the end), per channel — the search's criterion (the target is fitted on [0, N) with
  /// everything zero outside). The controller runs ΔF differently over the last d samples: as
  /// a filter on the held input (FeedforwardController::
  /// feedforward). @throws InvalidArgument("signal") on a sample-time mismatch.
  Signal apply(const Signal& x) const;
  /// ΔF(e^{j2πfT}) = e^{j2πfTd} B/A.
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// All roots of A strictly inside the unit circle.
  bool is_stable() const;
};

/// Ranges are inclusive; defaults are seed 000's search (d 0…15, m 0…20, n 0…20).
struct DeltaFSearchSpec {
  int d_min = 0, d_max = 15;
  int m_min = 0, m_max = 20;
  int n_min = 0, n_max = 20;
  UnstableCandidates unstable = UnstableCandidates::kExclude;
  /// A candidate counts as stable only with every pole within the radius 1 − pole_margin
  /// (Schur–Cohn on A(ρz), ρ = 1 − margin; the reflection of kReflectPoles moves poles onto that
  /// radius). 0: strictly inside the unit circle. A pole at 1 − δ rings for ~1/δ samples and
  /// multiplies the DC gain of 1/A by up to 1/δ (seed 000's ΔF on dai-double-mass: 0.99976,
  /// DC gain 27× the snap coefficient). In [0, 1).
  double pole_margin = 0.0;
  /// How search_deltaf runs its per-(d, n) tasks: parallel_for(count, task) must call task(0) …
  /// task(count − 1) exactly once each, in any order and on any threads (each task writes only
  /// its own output). Core has no threads of its own: a caller that wants several cores passes
  /// one (the daemon's jobs and the benchmark do). Unset: one after another. The result does not
  /// depend on it; the oracle search_deltaf_independent ignores it.
  std::function<void(int count, const std::function<void(int)>& task)> parallel_for = nullptr;
  /// Asked between row blocks of the QR and between (d, n) tasks (each a fraction of a second
  /// at the largest sizes the daemon's budget allows); false: search_deltaf throws Cancelled.
  /// Called from the threads parallel_for runs tasks on. Unset: never cancelled.
  std::function<bool()> keep_going = nullptr;
};

/// What search_deltaf will take for `samples` samples on `threads` threads: its peak heap and
/// its floating-point operations (the row-block QR, the per-(d, n) QRs of R's columns, the
/// output errors of every candidate), counted from the spec before anything is allocated, so
/// that a caller can refuse a search that would not fit (d = [0, 24999] at N = 10⁵ once built a
/// 20 GB matrix).
struct DeltaFSearchCost {
  Eigen::Index columns = 0;  ///< K: distinct regressor columns (n_max + d_max − d_min + m_max + 2)
  double bytes = 0.0;        ///< upper bound of the heap the search allocates
  double flops = 0.0;        ///< floating-point operations (multiply-adds count two)
};
DeltaFSearchCost deltaf_search_cost(const DeltaFSearchSpec& spec, Eigen::Index samples, int threads = 1);
/// @throws InvalidArgument("pole_margin") outside [0, 1); ("d" | "m" | "n") for an empty range, m or n < 0 or > 60, |d| ≥ N/4,
///         or more parameters than samples (n + m + 1 ≥ N), naming the range.
void validate(const DeltaFSearchSpec& spec, Eigen::Index samples);

struct DeltaFCandidate {
  int d = 0, m = 0, n = 0;
  double equation_error_rms = 0.0;  ///< √(Σ ε² / N), target units
  /// RMS of t − ŷ of the filter as it runs (of the stabilized filter if stabilized); NaN when
  /// the candidate is not ranked (unstable and excluded, or rank deficient).
  double output_error_rms = 0.0;
  bool stable = false;        ///< A(z) has all roots within 1 − pole_margin (strictly inside the unit circle for 0)
  bool stabilized = false;    ///< output error is that of the stabilized filter
  bool rank_deficient = false;///< the regressor has a column within 1e-10 of the span of the
                              ///< others (scaled): an over-parameterized model, not ranked
  bool ranked() const;
};

struct DeltaFSearchResult {
  /// Every (d, m, n) of the spec, ordered by d, then n, then m.
  std::vector<DeltaFCandidate> candidates;
  /// The best ranked candidate for each d (NaN output error if none is ranked), ordered by d:
  /// the curve of seed 000 Fig. 8a / 14a.
  std::vector<DeltaFCandidate> best_per_d;
  /// The smallest equation error per d regardless of stability (what the least squares alone
  /// would pick), for comparison.
  std::vector<DeltaFCandidate> best_equation_error_per_d;
  DeltaFCandidate best;
  DeltaFModel best_model;
  bool found = false;  ///< false if no candidate is ranked (then best/best_model are unset)
  int stable_count = 0, unstable_count = 0, rank_deficient_count = 0;
  double target_rms = 0.0;
  std::string selection_rule;
};

/// The fast search: the R factor of the N × K matrix of every distinct column (the n_max target
/// lags, the input shifted by d_min − m_max … d_max, the target, each scaled to unit norm),
/// computed by Householder QR over blocks of max(K, 1024) rows stacked under the R so far (TSQR:
/// the N × K matrix is never formed, memory O(K² + K·block)); then per (d, n) one QR of the
/// K × (n + m_max + 1) block of R — whose leading columns solve every m at once (order-recursive
/// least squares). Cost O(N K² + D·N_n·K·(n+M)² + Σ N (m + n)) for the output errors
/// (deltaf_search_cost counts it).
/// @throws InvalidArgument("target" | "input") on length/sample-time mismatch, non-finite or
///         all-zero signals, more than one channel; as validate(); Cancelled when
///         spec.keep_going says so.
DeltaFSearchResult search_deltaf(const Signal& target, const Signal& input, DeltaFInput input_kind,
                                 const DeltaFSearchSpec& spec);

/// The slow obvious implementation, kept as the test and benchmark oracle: every (d, m, n)
/// solved on its own N × (n + m + 1) regressor by Householder QR.
DeltaFSearchResult search_deltaf_independent(const Signal& target, const Signal& input, DeltaFInput input_kind,
                                             const DeltaFSearchSpec& spec);

/// One equation-error fit of the given structure (independent QR).
/// @throws as search_deltaf; InvalidArgument("m") if the regressor is rank deficient.
DeltaFModel fit_deltaf(const Signal& target, const Signal& input, DeltaFInput input_kind, int d, int m, int n);

/// Seed 000's own rule for d (sec. V-B, Fig. 8a: "the best fitting is attained when d ≥ 4 … the
/// fitting result remains unchanged when d is larger than a certain value", sec. VII-B): the
/// smallest d whose best ranked output error is within (1 + tolerance) of the smallest over all d —
/// where the curve of best_per_d reaches its floor — beside the global minimum the search ranks
/// first (a larger d that fits marginally better). Unset if nothing is ranked.
std::optional<DeltaFCandidate> first_flat_d(const DeltaFSearchResult& result, double tolerance = 0.1);

/// Schur–Cohn (step-down) test: true iff every root of z^n + a_1 z^{n−1} + … + a_n lies
/// strictly inside the unit circle. a = (1, a_1, …, a_n). O(n²).
bool schur_cohn_stable(const Eigen::Ref<const Eigen::VectorXd>& a);

}  // namespace fftune
