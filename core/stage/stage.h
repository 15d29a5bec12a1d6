#pragma once
/// @file
/// The stage: whatever runs a trial (DESIGN.md "stage"). Every learning procedure talks to a
/// stage through this interface and does not know whether it is the virtual stage (simulator)
/// or a lab stage whose trials arrive by upload.

#include <cstdint>
#include <optional>

#include "core/signal/signal.h"

namespace fftune {

/// Where the feedforward enters the loop (seed 002 Fig. 6).
enum class FeedforwardStructure {
  kParallel,  ///< added to the control signal: u = u_fb + u_ff (channels = plant inputs)
  kSerial,    ///< added to the reference: controller input r + u_ff − y (channels = outputs)
};

/// What one trial measured. All signals have the trial's length and sample time.
/// | signal | channels | meaning |
/// |--------|----------|---------|
/// | r      | outputs  | reference position |
/// | y      | outputs  | measured position (with measurement noise) |
/// | e      | outputs  | tracking error r − y as measured |
/// | u_ff   | inputs (parallel) or outputs (serial) | feedforward applied |
/// | u_fb   | inputs   | feedback controller output |
struct TrialSignals {
  Signal r, y, e, u_ff, u_fb;
  /// Per plant input, from a stage that knows its actuators' range (the virtual stage with an
  /// InputRange); empty otherwise: samples at which the commanded input (u_fb + u_ff in
  /// parallel, u_fb in serial) was clipped, and the largest |command| (input unit).
  Eigen::VectorXi saturated_samples{};
  Eigen::VectorXd command_peak{};
};

/// Input of one trial.
struct TrialInput {
  /// Reference position, N samples; channels ≤ outputs (missing channels are held at zero).
  Signal reference;
  /// Feedforward; N samples; channels = inputs (parallel) or outputs (serial). Empty (0 samples)
  /// means none.
  Signal feedforward;
  /// Seed of this trial's measurement noise; unset: the stage draws a fresh seed.
  std::optional<std::uint64_t> noise_seed;
};

/// Runs trials. Implementations document their thread-safety.
class Stage {
 public:
  virtual ~Stage() = default;
  /// Runs one trial. @throws InvalidArgument("reference"|"feedforward") on length, channel or
  ///         sample-time mismatch.
  virtual TrialSignals run(const TrialInput& input) = 0;
  /// Sample time of the stage's control loop.
  virtual double sample_time_s() const = 0;
  virtual int inputs() const = 0;
  virtual int outputs() const = 0;
  virtual FeedforwardStructure structure() const = 0;
};

}  // namespace fftune
