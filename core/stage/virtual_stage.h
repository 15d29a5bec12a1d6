#pragma once
/// @file
/// The virtual stage: a simulator of the closed loop of seed 000 Fig. 2 / seed 002 Fig. 6,
/// SISO and MIMO, with a "true" plant that may differ from the nominal model used for design,
/// seeded measurement noise, and an optional repeatable disturbance.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "core/lti/state_space.h"
#include "core/stage/stage.h"

namespace fftune {

/// A disturbance that repeats from trial to trial (what ILC learns and model-based feedforward
/// cannot), added at the plant input.
struct RepeatableDisturbance {
  /// Position-dependent force ripple (linear-motor cogging) on input i:
  /// d_i = cogging_amplitude[i] · sin(2π y_i / cogging_pitch_m), with y the plant output before
  /// the input at that sample acts. Empty: none.
  Eigen::VectorXd cogging_amplitude;
  double cogging_pitch_m = 0.0;
  /// A fixed time profile added at the plant input (samples × inputs), zero beyond its end.
  std::optional<Signal> input_profile;
};

/// The physical range of each plant input (the amplifier's output, in the input unit, about the
/// operating point the linear model holds at): min < 0 < max per input.
struct InputRange {
  Eigen::VectorXd min, max;
};

struct VirtualStageConfig {
  StateSpace plant;       ///< the true plant P (discrete), inputs → outputs
  StateSpace controller;  ///< feedback K (discrete), error (outputs) → control (inputs)
  FeedforwardStructure structure = FeedforwardStructure::kParallel;
  Eigen::VectorXd noise_std;  ///< measurement-noise σ per output (output units); empty: none
  std::uint64_t seed = 1;     ///< base seed; trial n without its own seed uses seed + n
  std::optional<RepeatableDisturbance> disturbance;
  /// Unset: an ideal amplifier. Set: the commanded input is clipped to it as a saturating
  /// amplifier does (the feedback controller is not told: no anti-windup).
  std::optional<InputRange> input_range = std::nullopt;
};

/// Simulates, per sample k (zero initial state of plant and controller):
///   y_k   = C_p x_k + D_p u_k,          y_meas = y_k + n_k,  n_k ~ N(0, σ²) (seeded)
///   e_k   = r_k − y_meas                 (the tracking error as measured)
///   parallel: u_fb = K (r − y_meas),     u = sat(u_fb + u_ff) + d
///   serial:   u_fb = K (r + u_ff − y_meas), u = sat(u_fb) + d
/// sat = clipping to input_range per input (identity when unset; the disturbance d is a force at
/// the plant, after the amplifier), solving the algebraic loop when D_p D_K ≠ 0 (unsaturated:
/// with D_p ≠ 0 and a clipped sample the loop is solved as if unclipped, then clipped). The
/// trial reports, per input, the samples clipped and the largest |command| (TrialSignals).
/// Thread-safety: run() mutates the trial counter; use one instance per thread.
class VirtualStage final : public Stage {
 public:
  /// @throws InvalidArgument("plant"|"controller"|"noise_std"|"disturbance"|"input_range") on
  ///         continuous or mismatched systems, wrong vector sizes, negative σ, an ill-posed loop,
  ///         or a range without min < 0 < max per input.
  explicit VirtualStage(VirtualStageConfig config);

  TrialSignals run(const TrialInput& input) override;
  double sample_time_s() const override { return config_.plant.time_base().sample_time_s(); }
  int inputs() const override { return config_.plant.inputs(); }
  int outputs() const override { return config_.plant.outputs(); }
  FeedforwardStructure structure() const override { return config_.structure; }
  const VirtualStageConfig& config() const noexcept { return config_; }

 private:
  VirtualStageConfig config_;
  std::uint64_t trials_run_ = 0;
};

/// Standard normal samples from a seeded 64-bit Mersenne Twister through the Box–Muller
/// transform (written here, not std::normal_distribution, so that a seed gives the same noise
/// with every standard library).
Eigen::MatrixXd seeded_normal(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed);

}  // namespace fftune
