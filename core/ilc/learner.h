#pragma once
/// @file
/// An ILC session's learning loop on one axis and reference, as a step-by-step state machine so
/// that the same learner runs on the virtual stage (by itself) and on a lab stage (one uploaded
/// trial at a time):
///   feedforward() → the stage runs the trial with it → submit(trial) → feedforward() …
///
/// Algorithms (DESIGN.md "ILC session parameters"):
///  - kModelInversion (seed 002 eq. 3, 13): w_{j+1} = Q (w_j + γ P̂_inv e_j), with P̂ the nominal
///    process from the feedforward input to the error — S G (parallel) or T (serial), eq. 1 — and
///    P̂_inv its stable inverse (1-step delayed inverse, stable/anticausal split, forward shift).
///  - kTcInversion (seed 000 sec. III): u_{k+1} = Q (u_k + γ T̂_c⁻¹ u_fb,k), with T̂_c⁻¹ the
///    NMPZITC (default) or ZPETC inverse of the nominal complementary sensitivity (SISO,
///    parallel), computed in state space (inversion/approximate_inverse.h), u_fb held beyond
///    the trial. Since u_fb = K e, T_c⁻¹ u_fb = S_i⁻¹ e: the same ideal update, a different
///    inverse. The error contracts per iteration by |Q| |1 − γ F T_c| (seed 002 eq. 5 with
///    L = γ F K); NMPZITC leaves F T_c = B_u(z)/B_u(1), which exceeds that bound where T_c keeps
///    zeros on or near the unit circle (a Tustin controller's k zeros at z = −1: 1.29 for k = 3).
///    Where the chosen inverse's contraction exceeds 1 (NMPZITC on a T_c with a zero at z = 1.5;
///    with a Tustin controller's zeros at −1), the same update T_c⁻¹ u_fb = (S G)⁻¹ e is computed
///    through the stable inverse of S G (as kModelInversion), in which the controller's zeros
///    cancel, and the learner says so in notes() — the session's status reason.
///  - kNoilc (seed 003 Theorem 1): u_{i+1} = argmin J with weights w_e, w_u, w_du (ilc/noilc.h).
///
/// Safety (a stage must never be handed a runaway signal): a candidate feedforward whose
/// max |w| exceeds u_limit, or that is not finite, is never handed out — the session is marked
/// diverged and feedforward() stays the last safe signal. The session is also marked diverged
/// when the error grows: rms of a trial > divergence_growth × the best rms so far.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/ilc/noilc.h"
#include "core/ilc/q_filter.h"
#include "core/inversion/stable_inversion.h"
#include "core/presets/presets.h"
#include "core/signal/preview_filter.h"
#include "core/stage/stage.h"
#include "core/trajectory/reference.h"

namespace fftune {

enum class IlcAlgorithm { kModelInversion, kTcInversion, kNoilc };
enum class TcInverse { kNmpzitc, kZpetc };
enum class IlcStatus { kWaitingForTrial, kConverged, kDiverged, kStopped };

/// "model_inversion", "tc_inversion", "noilc" / "waiting_for_trial", "converged", … .
std::string to_string(IlcAlgorithm a);
std::string to_string(IlcStatus s);

struct IlcSettings {
  IlcAlgorithm algorithm = IlcAlgorithm::kModelInversion;
  double gamma = 1.0;                  ///< learning gain 0 < γ ≤ 1 (seed 002 eq. 8)
  QFilter q = QFilter::none();
  int max_iterations = 10;             ///< trials after which the session stops (≥ 1)
  double u_limit = 1e300;              ///< largest |feedforward| ever handed out (input units)
  double divergence_growth = 3.0;      ///< rms > growth × best rms ⇒ diverged
  double convergence_tolerance = 0.01; ///< |Δrms|/rms below this ⇒ converged
  TcInverse tc_inverse = TcInverse::kNmpzitc;
  NoilcWeights noilc;
};

/// One learning iteration: the trial measured with the feedforward of that iteration.
struct IlcIteration {
  int iteration;                 ///< 0 = the first trial (feedforward zero unless restored)
  Eigen::VectorXd rms;           ///< per channel, of the error
  Eigen::VectorXd max_abs;       ///< per channel
  double feedforward_max_abs;    ///< max |w| of the feedforward applied in that trial
};

class IlcLearner {
 public:
  /// Precomputes the learning filter from the nominal model.
  /// @param base_feedforward applied underneath the learned signal in every trial (e.g. the
  ///        acc/jerk/snap feedforward of seed 000 V-B); empty: none.
  /// @throws InvalidArgument("algorithm" | "gamma" | "max_iterations" | "u_limit" | "q" |
  ///         "reference" | "plant") for invalid settings, a Q whose sample time or profile length
  ///         does not fit, or a model the algorithm cannot invert.
  IlcLearner(const AxisModel& axis, const Reference& reference, IlcSettings settings, Signal base_feedforward = Signal::zeros(0, 1, 1.0));

  /// The total feedforward for the next trial (base + learned), channels per the structure.
  Signal feedforward() const;
  /// The learned part alone (the "ILC signal" of the current iteration).
  const Signal& learned() const noexcept { return learned_; }
  /// Learns from the trial measured with feedforward(); computes the next feedforward.
  /// @throws InvalidArgument("trial") if the session is not waiting for a trial, or the trial's
  ///         length, channels or sample time do not match.
  IlcStatus submit(const TrialSignals& trial);

  IlcStatus status() const noexcept { return status_; }
  const std::string& status_reason() const noexcept { return reason_; }
  /// What the learner decided while it was built (e.g. ZPETC instead of NMPZITC, and why);
  /// also the status reason until a status change replaces it.
  const std::vector<std::string>& notes() const noexcept { return notes_; }
  int iteration() const noexcept { return static_cast<int>(history_.size()); }
  const std::vector<IlcIteration>& history() const noexcept { return history_; }
  const IlcSettings& settings() const noexcept { return settings_; }
  int feedforward_channels() const noexcept { return static_cast<int>(learned_.channels()); }
  const Reference& reference() const noexcept { return reference_; }

  /// Resumes a stored session: its learned signal, history and status.
  /// @throws InvalidArgument("learned") on a shape mismatch.
  void restore(Signal learned, std::vector<IlcIteration> history, IlcStatus status, std::string reason);

  /// Stops the session (status stopped) with a reason.
  void stop(std::string reason);

 private:
  Signal learning_step(const TrialSignals& trial) const;

  AxisModel axis_;
  Reference reference_;
  IlcSettings settings_;
  Signal base_;
  Signal learned_;
  std::optional<StableInverse> inverse_;      // model inversion; tc_inversion through S G
  std::optional<PreviewFilter> tc_inverse_;   // seed 000
  std::optional<StateSpace> process_;         // NOILC
  IlcStatus status_ = IlcStatus::kWaitingForTrial;
  std::string reason_;
  std::vector<std::string> notes_;
  std::vector<IlcIteration> history_;
  double best_rms_ = 0.0;
};

/// Runs the learner on a stage until it leaves kWaitingForTrial or `iterations` trials ran.
/// `progress(i, n)` after each trial; returning false cancels (status stopped).
/// @return the trials measured, in order.
std::vector<TrialSignals> run_ilc(IlcLearner& learner, Stage& stage, int iterations,
                                  const std::function<bool(int, int)>& progress = nullptr);

}  // namespace fftune
