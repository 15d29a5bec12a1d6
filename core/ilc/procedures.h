#pragma once
/// @file
/// The tuning procedures of seed 002 run against a stage (virtual or lab):
///  - the Q-bandwidth search of sec. IV-B-2 / Fig. 10: raise Ω step by step, learn to
///    convergence at each step, stop at the first divergence; Ω*_LTI is the highest convergent;
///  - the LTV-Q tuning of sec. V / Fig. 14: Ω*_LTI → converged error → Wigner–Ville → α-segments
///    → Ω_β 10–20 % below Ω*_LTI → tune Ω_α, N_α over several learning iterations each → lower
///    Ω_β and repeat while it improves.
/// Both report progress through a callback that may cancel (return false).

#include <functional>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/ilc/bandwidth_profile.h"
#include "core/ilc/learner.h"
#include "core/ilc/wigner_ville.h"

namespace fftune {

/// progress(fraction 0…1, message) → false cancels.
using ProgressFn = std::function<bool(double, const std::string&)>;

struct LearningSpec {
  int iterations = 10;                 ///< learning iterations per candidate (the most, with a tolerance)
  double gamma = 1.0;
  int support = 50;                    ///< Gaussian Q support N_Q
  double u_limit = 1e300;
  double divergence_growth = 3.0;
  /// 0: run every iteration; a candidate converged if it did not diverge and its last error is
  /// at most 1.5× the best of the second half. > 0 (seed 002 sec. IV-B-2, "iterate until
  /// convergence"): iterate until the RMS error (norm over the axes) changes by less than this
  /// fraction between two iterations, then `confirm_iterations` more, none of which may end
  /// above (1 + 10·tolerance) times it; not converged if that does not happen within `iterations`.
  double convergence_tolerance = 0.0;
  int confirm_iterations = 10;  ///< bristow-pkm's 300 Hz Q settles at iteration 3 and grows past 10 % by 11
};

/// What the bandwidth search learns on.
enum class SearchExcitation {
  kReference,  ///< the reference given
  kStep,       ///< seed 002 sec. IV-B-2: "any trajectory that excites the system at all frequencies,
               ///< such as a step function": on every axis a step of the given reference's range at
               ///< a tenth of its length (at least 50 samples in), held to its end
};

struct BandwidthSearchSpec {
  double start_hz = 50.0;
  double step_hz = 50.0;
  double max_hz = 0.0;                 ///< 0: the Nyquist frequency
  LearningSpec learning;
  SearchExcitation excitation = SearchExcitation::kReference;
};

struct BandwidthStep {
  double bandwidth_hz;
  bool converged;                      ///< see LearningSpec::convergence_tolerance
  std::string status;                  ///< the learner's final status
  std::string reason;
  std::vector<IlcIteration> history;
  /// Eq. 5 with this Q from the axis's models: max_ω |Q| σ̄(I − γ P̂⁻¹ P), P the process of the
  /// axis's simulator plant (on a virtual stage the true plant; on a lab axis the nominal one,
  /// where it says only what the model predicts). < 1: convergence predicted.
  double eq5_max_product = 0.0;
};

/// The search's steps' excitation, as run.
Reference search_excitation(const Reference& reference, SearchExcitation excitation);

struct BandwidthSearchResult {
  double max_convergent_hz;            ///< Ω*_LTI; 0 if even the first step diverged
  /// Eq. 5's bound: the lowest frequency where σ̄(I − γ P̂⁻¹ P) ≥ 1 (+inf if none below Nyquist).
  double eq5_first_failure_hz = 0.0;
  std::vector<BandwidthStep> steps;
  Signal best_error;                   ///< the error of the last iteration at Ω*_LTI
  Signal best_feedforward;             ///< the learned signal at Ω*_LTI
};

/// @throws InvalidArgument for a bad spec (start/step ≤ 0, start above max), Cancelled.
BandwidthSearchResult q_bandwidth_search(const AxisModel& axis, Stage& stage, const Reference& reference, const BandwidthSearchSpec& spec,
                                         const ProgressFn& progress = nullptr);

struct LtvTuningSpec {
  std::optional<double> lti_bandwidth_hz;   ///< Ω*_LTI if known; else a bandwidth search runs
  BandwidthSearchSpec search;               ///< used when lti_bandwidth_hz is unset
  LearningSpec learning;
  int wigner_window = 64;                   ///< N_W
  SegmentDetection detection{0.0};          ///< its lti_bandwidth_hz is set from Ω*_LTI
  std::vector<double> beta_fractions = {0.8, 0.9, 0.7};   ///< Ω_β / Ω*_LTI, tried in order
  std::vector<double> alpha_factors = {2.0, 3.0, 4.0, 5.0}; ///< Ω_α / Ω*_LTI (capped below Nyquist)
  std::vector<int> alpha_widths = {3, 5, 7, 11, 15};        ///< N_α (samples)
  int smoothing_samples = 5;
};

struct LtvTuningResult {
  double lti_bandwidth_hz;
  std::vector<DetectedSegment> alpha_segments;
  BandwidthProfileSpec profile;             ///< the tuned profile
  Eigen::VectorXd profile_hz;               ///< Ω(k)
  Eigen::VectorXd feedback_max;             ///< per axis: max |e| without feedforward
  Eigen::VectorXd lti_max;                  ///< per axis: converged max |e| with the LTI Q at Ω*_LTI
  Eigen::VectorXd ltv_max;                  ///< per axis: converged max |e| with the tuned LTV Q
  struct Candidate {
    double beta_hz, alpha_hz;
    int width;
    bool converged;
    double max_error;                       ///< max over axes of the last iteration's max |e|
  };
  std::vector<Candidate> candidates;        ///< every profile tried, in order
  Signal lti_error = Signal::zeros(0, 1, 1.0);   ///< last-iteration error with the LTI Q
  Signal ltv_error = Signal::zeros(0, 1, 1.0);   ///< … and with the tuned LTV Q
  Signal ltv_feedforward = Signal::zeros(0, 1, 1.0);
  std::optional<BandwidthSearchResult> search;
};

/// @throws InvalidArgument for a bad spec, Cancelled.
LtvTuningResult ltv_q_tuning(const AxisModel& axis, Stage& stage, const Reference& reference, const LtvTuningSpec& spec,
                             const ProgressFn& progress = nullptr);

}  // namespace fftune
