#pragma once
/// @file
/// A generated family of motion and positioning loops (issue 18 "Any plant a lab brings"): the
/// plants a lab actually has, each with a feedback controller designed for it the way a control
/// engineer would, kept only where fftune's own loop analysis says the loop is stable with
/// PM ≥ 25° and GM ≥ 3 dB — and the checks every kept loop must pass. Shared by the CI suite
/// (tests/core/plant_family/plant_family_test.cc, ≥ 100 loops) and the bench driver
/// (bench/plant_family_bench.cc, ≥ 1000 loops, docs/reproductions.md).
///
/// Everything is drawn from one 64-bit seed per loop through std::mt19937_64 (whose output
/// sequence the C++ standard fixes) mapped to doubles by hand, so a seed gives the same loop with
/// every standard library.
///
/// Plants (continuous, force or voltage in, position out; SI units):
///  - rigid mass          1/(M s²)
///  - double mass         m1 driven, m2 on a spring k with damper c (resonance ω_r, damping ζ):
///                        collocated     (m2 s² + c s + k) / (s² (m1 m2 s² + c M s + k M)),
///                        non-collocated (c s + k)         / (s² (m1 m2 s² + c M s + k M)), M = m1 + m2
///  - mass–spring–damper  1/(m s² + c s + k), static gain 1/k
///  - piezo-like stage    g ∏ (s²/ω_a² + 2ζ s/ω_a + 1) / ∏ (s²/ω_r² + 2ζ s/ω_r + 1), a first
///                        resonance and 2–3 anti-resonance/resonance pairs above it, static gain g
/// with M (or m) log-uniform in 1e-3 … 1e3 kg, sample times log-uniform in 50 µs … 2 ms, an input
/// delay of 0 … 5 samples — none, an integer number of samples as an exact z^{-k}, or a
/// continuous τ by Padé of order 1–3 before ZOH — and ZOH, realized as fftuned realizes a model
/// typed as "tf" (companion form, balanced, minimal).
///
/// Controllers (continuous design, then Tustin — with a prewarp at the notch for some — or ZOH;
/// half of them then pass through their discrete transfer-function coefficients, as a user
/// types them): PID with filtered derivative, lead–lag, PI + double lead (seed 000's structure),
/// integral control for the static-gain plants; with a 2nd-order low-pass and a notch on the
/// first resonance where the draw says so. The gain is set so that |L| = 1 at the drawn
/// crossover on the discrete loop.
#include <cstdint>
#include <string>
#include <vector>

#include "core/lti/loop_analysis.h"
#include "core/lti/state_space.h"
#include "core/trajectory/reference.h"

namespace fftune::testing {

enum class PlantKind { kRigidMass, kCollocatedDoubleMass, kNonCollocatedDoubleMass, kMassSpringDamper, kPiezoStage };
enum class ControllerShape { kPid, kLeadLag, kPiDoubleLead, kIntegral };
enum class DelayKind { kNone, kSamples, kPade };
enum class ControllerMethod { kTustin, kTustinPrewarp, kZoh };

std::string to_string(PlantKind kind);
std::string to_string(ControllerShape shape);
std::string to_string(ControllerMethod method);

/// Everything drawn from the seed.
struct LoopSpec {
  std::uint64_t seed = 0;
  PlantKind plant = PlantKind::kRigidMass;
  double sample_time_s = 1e-3;
  double mass_kg = 1.0;          ///< M (total) or the MSD's m; NaN for the piezo stage
  double load_fraction = 0.5;    ///< m2/M of a double mass
  double resonance_hz = 0.0;     ///< first resonance (double mass, MSD natural frequency, piezo)
  double damping = 0.05;         ///< ζ of every mode
  std::vector<double> piezo_zeros_hz, piezo_poles_hz;  ///< anti-resonances, resonances (with the first)
  double static_gain = 0.0;      ///< MSD and piezo: m/N or m/V; 0 for plants with a rigid-body mode
  DelayKind delay = DelayKind::kNone;
  double delay_samples = 0.0;    ///< τ/T
  int pade_order = 0;
  ControllerShape controller = ControllerShape::kPid;
  bool notch = false, low_pass = false;
  ControllerMethod method = ControllerMethod::kTustin;
  bool typed_as_tf = false;      ///< the discrete controller passed through its tf coefficients
  double crossover_hz = 0.0;     ///< the design target (|L| = 1 there)
};

/// One loop as fftuned would hold it, with the truths the checks compare against.
struct GeneratedLoop {
  LoopSpec spec;
  std::string description;       ///< one line: kind, mass, resonance, ζ, delay, T, controller
  StateSpace plant;              ///< discrete nominal plant (= the simulator's true plant)
  StateSpace feedback;           ///< discrete controller
  bool kept = false;             ///< stable, PM ≥ 25°, |GM| ≥ 3 dB by analyze_loop, and settling
                                 ///< within 4000 samples (learning assumes a trial that ends at rest)
  std::string rejection;         ///< why not kept
  double phase_margin_deg = 0.0; ///< the smallest over every gain crossover
  double gain_margin_db = 0.0;   ///< the smallest |GM| over every phase crossover (+inf if none)
  double bandwidth_hz = 0.0;     ///< crossover of the smallest phase margin
  double settling_samples = 0.0; ///< 8 time constants of the slowest closed-loop pole
  Reference reference;           ///< a 4th-order move sized to the loop, 25 samples at rest before
                                 ///< it and at rest after it until the loop has settled
  /// M for plants with a rigid-body mode (u = M a + higher derivatives), else 0. A plant with a
  /// static gain has u = k y + c ẏ + m ÿ + …, whose acceleration coefficient in the planned
  /// alignment also takes k τ²/2 from the half-sample leads and the delay: its truth is k.
  double rigid_body_mass_kg = 0.0;
  double stiffness = 0.0;           ///< 1/static gain for MSD and piezo (the position coefficient), else 0
};

LoopSpec draw_loop(std::uint64_t seed);
/// @throws nothing: a design fftune cannot analyse is returned not kept, with the reason.
GeneratedLoop build_loop(const LoopSpec& spec);

/// The first `count` kept loops of seeds first_seed, first_seed + 1, …; `drawn` (if given)
/// receives how many seeds were drawn.
std::vector<GeneratedLoop> kept_loops(std::uint64_t first_seed, int count, int* drawn = nullptr);

// ---------------------------------------------------------------------------------------------
// The checks of issue 18 item 2 on one loop.

struct CheckSpec {
  int ilc_iterations = 5;          ///< learning iterations per ILC algorithm (trials 0 … n)
  double ilc_reduction = 10.0;     ///< required rms(trial 0) / rms(best of the learned trials)
  int pipeline_ilc_iterations = 6; ///< per ILC stage of the pipeline
  int deltaf_d_max = 4, deltaf_m_max = 4, deltaf_n_max = 3;  ///< the pipeline's ΔF ranges
  int iv_tasks = 4;
  double coefficient_tolerance = 0.03;  ///< on the fitted acceleration (or position) coefficient
};

/// What one check found.
struct CheckOutcome {
  std::string name;            ///< "tc_inversion", "model_inversion", "noilc", "pipeline", "iv_tuning", "coefficient"
  bool ok = false;
  bool refused = false;        ///< fftune said why it cannot (InvalidArgument on the model)
  std::string reason;          ///< why not ok (or the refusal), empty when ok
  std::string note;            ///< what the learner decided and said (IlcLearner::notes), if anything
  double figure = 0.0;         ///< ILC: the rms reduction; coefficient: relative error; pipeline: rms ratio recommended/basis
};

struct LoopOutcome {
  std::vector<CheckOutcome> checks;
  bool all_ok() const;
};

/// Runs every check; never throws (a thrown error is a failed check with its message).
LoopOutcome check_loop(const GeneratedLoop& loop, const CheckSpec& spec);

}  // namespace fftune::testing
