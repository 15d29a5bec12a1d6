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

struct VirtualStageConfig {
  StateSpace plant;       ///< the true plant P (discrete), inputs → outputs
  StateSpace controller;  ///< feedback K (discrete), error (outputs) → control (inputs)
  FeedforwardStructure structure = FeedforwardStructure::kParallel;
  Eigen::VectorXd noise_std;  ///< measurement-noise σ per output (output units); empty: none
  std::uint64_t seed = 1;     ///< base seed; trial n without its own seed uses seed + n
  std::optional<RepeatableDisturbance> disturbance;
};

/// Simulates, per sample k (zero initial state of plant and controller):
///   y_k   = C_p x_k + D_p u_k,          y_meas = y_k + n_k,  n_k ~ N(0, σ²) (seeded)
///   e_k   = r_k − y_meas                 (the tracking error as measured)
///   parallel: u_fb = K (r − y_meas),     u = u_fb + u_ff + d
///   serial:   u_fb = K (r + u_ff − y_meas), u = u_fb + d
/// solving the algebraic loop when D_p D_K ≠ 0.
/// Thread-safety: run() mutates the trial counter; use one instance per thread.
class VirtualStage final : public Stage {
 public:
  /// @throws InvalidArgument("plant"|"controller"|"noise_std"|"disturbance") on continuous or
  ///         mismatched systems, wrong vector sizes, negative σ, or an ill-posed loop.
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
