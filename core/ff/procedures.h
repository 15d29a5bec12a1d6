#pragma once
/// @file
/// The feedforward-tuning procedures, run against a stage (virtual, or a lab rig behind the
/// Stage interface):
///  - the whole procedure of seed 000 (run_pipeline): learn ILC → fit the acc/jerk/snap basis →
///    learn the residual with that feedforward applied → ΔF search → evaluate;
///  - iterative, task-by-task tuning (IterativeTuner): IV basis tuning (seed 001 Procedure 1),
///    polynomial-basis tuning (the same with the position term, seed 003's C_3) and MDI-ILC
///    (seed 003 Procedure 1), each turning the trial of task j into the controller of task j + 1
///    for whatever reference task j + 1 runs;
///  - the comparison of methods on one schedule of references (seed 003 Tables 1–2).
/// SISO axes with parallel feedforward for the iterative methods (their derivations assume
/// u = C_fb e + C_ff r); the pipeline works in the stage's feedforward channel either way.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/ff/controller.h"
#include "core/ilc/rest_needs.h"
#include "core/ff/deltaf.h"
#include "core/ff/iv_tuning.h"
#include "core/ff/least_squares.h"
#include "core/ff/mdi.h"
#include "core/ilc/learner.h"
#include "core/ilc/noilc.h"
#include "core/ilc/procedures.h"
#include "core/presets/presets.h"
#include "core/stage/stage.h"

namespace fftune {

/// u_ff of the controller on the reference, run once on the stage.
/// @throws as FeedforwardController::feedforward; InvalidArgument("reference") if the stage
///         is not SISO.
TrialSignals run_controller(const FeedforwardController& controller, Stage& stage, const Reference& reference,
                            std::optional<std::uint64_t> noise_seed = std::nullopt);

// ---------------------------------------------------------------------------------------------
// Seed 000: the whole procedure.

/// Which ΔF candidate the pipeline's controller uses.
enum class DeltaFSelection {
  kMinimum,    ///< the smallest output error over every (d, m, n)
  kFirstFlat,  ///< seed 000's rule: the smallest d where the best-per-d curve reaches its floor (first_flat_d)
};

struct PipelineSpec {
  IlcSettings ilc;           ///< defaults below: tc_inversion (seed 000 sec. III), 8 iterations
  BasisSpec basis;           ///< acceleration, jerk, snap, planned
  DeltaFInput deltaf_input = DeltaFInput::kSnap;
  DeltaFSearchSpec search;   ///< d 0…15, m 0…20, n 0…20; pole_margin: kDeltaFPoleMargin below
  DeltaFSelection deltaf_selection = DeltaFSelection::kMinimum;
  double flat_tolerance = 0.1;  ///< of first_flat_d
  bool pad_references = true;   ///< add the rest a reference lacks (pipeline_padding); false: as given
  PipelineSpec();
};

/// The pipeline's default ΔF pole margin: every pole of a ΔF candidate within |z| ≤ 1 − 1e-3,
/// i.e. a time constant of at most 1000 samples. Measured on seed 000's procedure
/// (dai-double-mass, trajectories one and two, full search; docs/reproductions.md): margin 0
/// selects (d, m, n) = (7, 15, 1) with its pole at 0.99976 and a DC gain 26.6× the snap
/// coefficient, 20.9×/19.7× below basis alone; 1e-3 selects (3, 10, 1), pole 0.99731, DC gain
/// 2.2×, 5.3×/5.1× below basis; 3e-4 still keeps a pole at 0.99959 (DC gain 15×); 1e-2 leaves
/// 2.1×. Seed 000 itself imposes none (pole_margin = 0 reproduces it).
inline constexpr double kDeltaFPoleMargin = 1e-3;

/// Whether ΔF joins the recommended controller (issue 18 item 3): only if basis + ΔF has a
/// lower RMS error than the basis alone on the training reference and on every evaluation
/// reference; otherwise the basis is recommended and `reason` says where ΔF was worse.
struct DeltaFDecision {
  bool accepted = false;
  std::string reason;
  double pole_margin = 0.0;       ///< the margin the search used
  double pole_radius = 0.0;       ///< max |pole| of the selected ΔF (NaN if none was found)
  /// ΔF(1) = B(1)/A(1) over the basis coefficient of ΔF's input derivative (snap or
  /// acceleration): how much static feedforward ΔF adds to the basis term it sits beside (NaN
  /// when the basis lacks that term or none was found).
  double dc_gain_relative_to_basis = 0.0;
};

/// The rest the pipeline added around a reference that starts or ends moving (issue 18 item 4):
/// the learning needs the plant's delay, the preview of T_c's non-minimum-phase zeros and ΔF's
/// forward shift d before the move, and the loop's settling after it. Every stage runs on the
/// padded references (the reference held at its first and last position), and says so.
struct PipelinePadding {
  Eigen::Index lead_in = 0;       ///< samples at rest added before the training reference
  Eigen::Index dwell = 0;         ///< samples at rest added after it
  Eigen::Index lead_in_needed = 0, dwell_needed = 0;  ///< what the loop needs (rest already there counts)
  std::string reason;             ///< empty when nothing was added
};
/// From core/ilc/rest_needs.h: the loop's needs (loop_rest_needs with ΔF's d_max as extra lead)
/// for this reference.
PipelinePadding pipeline_padding(const RestNeeds& loop, const Reference& reference, double sample_time_s, int d_max);

/// One row of the result: a stage of the procedure evaluated on one reference.
/// Names: "no_feedforward", "basis", "basis+ilc" (training reference: the residual ILC signal
/// learned there), "basis+training_ilc" (other references: that same signal applied as it is, cut
/// or zero-padded to their length — seed 000 Fig. 9b e2), "basis+deltaf" (the selected ΔF),
/// "basis+deltaf_d0" (the best ΔF with d = 0, when the range holds 0 — Fig. 9a e3, what
/// non-causality buys).
struct PipelineStage {
  std::string name;
  int reference_index = 0;   ///< 0 = the training reference, 1… = the others in order
  double rms = 0.0, max_abs = 0.0;
  Signal error = Signal::zeros(0, 1, 1.0);
};

struct PipelineResult {
  std::vector<IlcIteration> ilc_history;       ///< learning on the training reference
  Signal ilc_signal = Signal::zeros(0, 1, 1.0);  ///< the converged ILC signal u_ILC
  LeastSquaresFit basis_fit;                   ///< of u_ILC on the basis (eq. 13–15)
  std::vector<IlcIteration> residual_history;  ///< learning with the basis applied
  Signal residual_signal = Signal::zeros(0, 1, 1.0);  ///< the residual ILC signal (target of ΔF)
  DeltaFSearchResult search;
  std::optional<FeedforwardController> basis;         ///< always set by run_pipeline
  /// The selected candidate as a controller; absent if no ΔF candidate is ranked.
  std::optional<FeedforwardController> basis_deltaf;
  DeltaFDecision deltaf_decision;  ///< about the selected candidate
  /// "basis+deltaf" when deltaf_decision.accepted, else "basis": never a controller that is
  /// worse than the basis alone on a reference the pipeline evaluated; "none" when the basis
  /// itself is not better than no feedforward on one of them.
  std::string recommended = "basis";
  std::string recommendation_reason;  ///< why `recommended`, naming the reference that decided
  /// Both choices of d: search.best (the minimum) and seed 000's first flat d; `selected` is the
  /// one basis_deltaf uses (spec.deltaf_selection).
  std::optional<DeltaFCandidate> first_flat;
  std::optional<DeltaFCandidate> selected;
  std::optional<DeltaFCandidate> best_d0;            ///< the best ranked candidate with d = 0
  PipelinePadding padding;                           ///< of the training reference (the others get the same)
  /// The training reference as the stages ran on it (padded): what ilc_signal, residual_signal
  /// and the training stages' errors are aligned with.
  std::optional<Reference> training;
  std::vector<PipelineStage> stages;
};

/// @param others further references (same sample time) to evaluate the controllers on.
/// @throws InvalidArgument for a bad spec or references; Cancelled through progress.
PipelineResult run_pipeline(const AxisModel& axis, Stage& stage, const Reference& training, const std::vector<Reference>& others,
                            const PipelineSpec& spec, const ProgressFn& progress);

// ---------------------------------------------------------------------------------------------
// Iterative tuning, task by task.

enum class TuningMethod {
  kIvBasis,          ///< seed 001: ψ_v … ψ_s (or the given terms), IV with bootstrap
  kPolynomialBasis,  ///< seed 003's C_3: position … jerk FIR basis (a piezo has static gain)
  kMdi,              ///< seed 003: C_db(θ) C_mb
};
std::string to_string(TuningMethod method);
/// "iv" | "basis" | "mdi". @throws InvalidArgument("method").
TuningMethod tuning_method_from_string(const std::string& name);

struct TuningSpec {
  TuningMethod method = TuningMethod::kIvBasis;
  IvSettings iv;          ///< for the two basis methods (terms default per method)
  MdiSettings mdi;
  /// Optional cap on |u_ff| handed to the stage (input units): a task whose feedforward would
  /// exceed it is not run and the tuning stops (diverged).
  double u_limit = 1e300;
  /// A task whose RMS error exceeds this many times divergence_baseline() stops the run (diverged).
  double divergence_growth = 3.0;
};

struct TuningIteration {
  int iteration = 0;           ///< task index, 0 = first (θ = 0: feedback only)
  int reference_index = 0;     ///< into the schedule's references
  double rms = 0.0, max_abs = 0.0;
  Eigen::VectorXd theta;       ///< the parameters the task ran with
  double condition_number = 0.0;  ///< of the update computed from this task
  // The IV / basis update computed from this task (empty / 0 for MDI):
  Eigen::VectorXd standard_errors{};  ///< of θ^Δ (IvUpdate::fit.standard_errors)
  double noise_std = 0.0;            ///< IvUpdate::noise_std
  int bootstrap_iterations = 0;
  bool bootstrap_converged = false;
  double bootstrap_change_se = 0.0;
  std::string warning{};             ///< IvUpdate::warning
};

/// The state of one tuning run: the current θ, and the update from each measured task.
class IterativeTuner {
 public:
  /// @throws InvalidArgument("axis") unless SISO with parallel feedforward; as validate().
  IterativeTuner(const AxisModel& axis, TuningSpec spec);
  /// The controller of the current θ.
  FeedforwardController controller() const;
  /// Learns from the task just run with controller() on `reference` (reference_index is only
  /// recorded). @throws as iv_update / mdi_update.
  void submit(const TrialSignals& trial, int reference_index);
  const std::vector<TuningIteration>& history() const noexcept { return history_; }
  const Eigen::VectorXd& theta() const noexcept { return theta_; }
  const TuningSpec& spec() const noexcept { return spec_; }
  /// Restores a stored state (θ and history). @throws InvalidArgument("theta") on a size mismatch.
  void restore(Eigen::VectorXd theta, std::vector<TuningIteration> history);

 private:
  const AxisModel* axis_;
  TuningSpec spec_;
  std::optional<MdiModelPart> model_;
  Eigen::VectorXd theta_;
  std::vector<TuningIteration> history_;
};

/// One reference of a schedule, run for `iterations` consecutive tasks.
struct ScheduleEntry {
  const Reference* reference;
  int iterations;
};
/// @throws InvalidArgument("schedule") if empty or a reference's sample time differs.
void validate_schedule(const std::vector<ScheduleEntry>& schedule, double sample_time_s);

/// The RMS error the last task of `history` is judged against for divergence: the best earlier
/// task on the same reference_index, or — on a reference not run before, where a larger error is
/// no sign of divergence — the first task (θ as started, feedback only). +inf for one task.
double divergence_baseline(const std::vector<TuningIteration>& history);

/// Whether the last task of `history` diverged: its RMS error is not finite or exceeds `growth`
/// times divergence_baseline. The one rule of both stages (run_tuning on the virtual stage, the
/// server's lab uploads): a diverged session goes back to θ of `restore` — the best earlier task
/// on that reference, or the first task's — and `reason` says so in the user's words.
struct TaskVerdict {
  bool diverged = false;
  std::string reason;       ///< empty unless diverged
  std::size_t restore = 0;  ///< index into history of the task whose θ to go back to
};
TaskVerdict judge_last_task(const std::vector<TuningIteration>& history, double growth);

/// How a run ended: "completed", or why it stopped early.
struct TuningOutcome {
  bool completed = true;
  bool diverged = false;     ///< the error grew past divergence_growth × the best
  std::string reason;        ///< empty when completed
};

/// Runs the schedule task by task on the stage (the tuner's θ after the last update is the
/// result: tuner.controller()). Stops early (without throwing) if u_limit would be exceeded, or
/// when a task's RMS error exceeds divergence_growth × divergence_baseline — then the tuner is
/// restored to the θ the best task on that reference ran with (or the first task's).
TuningOutcome run_tuning(IterativeTuner& tuner, Stage& stage, const std::vector<ScheduleEntry>& schedule, const ProgressFn& progress);

// ---------------------------------------------------------------------------------------------
// Comparison of methods (seed 003 Tables 1–2, Fig. 9/11).

struct CompareSpec {
  /// Among "zpetc", "zmetc", "nmpzitc" (fixed model inverses), "noilc" (seed 003 Theorem 1 on the
  /// nominal process sensitivity, the learned signal carried across reference changes), "ilc"
  /// (seed 000's T_c^{-1} u_fb model-inversion ILC, carried the same way), "basis"
  /// (polynomial basis, IV), "iv" (seed 001 basis, IV), "mdi" (IV), "basis_ls", "mdi_ls" (the
  /// least-squares variants).
  std::vector<std::string> methods;
  NoilcWeights noilc;
  int mdi_taps = 4;
  MdiStructure mdi_structure = MdiStructure::kShifted;
  /// When the axis's stage has an input range (axis.simulator.input_range): raise noilc.wu to the
  /// smallest value that keeps NOILC's feedforward within 80 % of it on the nominal model, the
  /// stage's sensor noise included (noilc_weights_within over the schedule's references, at most
  /// 5 iterations each). With W_u = 0 the
  /// update inverts the last samples without bound (330 V against ±5 V on feng-piezo).
  bool noilc_within_range = true;
};

struct CompareIteration {
  int iteration = 0;
  int reference_index = 0;
  std::map<std::string, double> rms, max_abs;
  /// Per method: the largest |u| commanded (u_fb + u_ff, over inputs and samples; input unit)
  /// and the samples the stage clipped (0 without an input range).
  std::map<std::string, double> max_u;
  std::map<std::string, int> saturated_samples;
};

struct CompareResult {
  /// The NOILC weights used (noilc, or as chosen within the input range) and the choice.
  NoilcWeights noilc_weights;
  std::optional<NoilcWeightChoice> noilc_choice;
  std::vector<CompareIteration> iterations;
  std::map<std::string, Signal> last_errors;   ///< each method's error in the last iteration
  std::map<std::string, FeedforwardController> controllers;  ///< final controllers (not noilc)
};

/// @throws InvalidArgument("methods") unless a non-empty list of known methods, each once (the
///         offending one named).
void validate_methods(const std::vector<std::string>& methods);

/// @throws as validate_methods, InvalidArgument("schedule");
///         ("schedule") for noilc with references of different lengths; Cancelled.
CompareResult compare_methods(const AxisModel& axis, Stage& stage, const std::vector<ScheduleEntry>& schedule,
                              const CompareSpec& spec, const ProgressFn& progress);

}  // namespace fftune
