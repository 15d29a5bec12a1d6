#include <cmath>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/presets/design_helpers.h"
#include "core/presets/feng_parameters.h"
#include "core/presets/presets.h"

namespace fftune {

using namespace preset_design;

Zpk feng_plant_zpk(double gain_scale, double resonance_hz, double anti_resonance_hz) {
  using namespace feng;
  const double T = kSampleTimeS;
  // Seed 003 eq. 32, zeros: (z − 0.9967), the lightly damped pair read as the 160 Hz
  // anti-resonance (printed z² − 2z + 0.9996), (z² − 1.7z + 0.9532), and the NMP pair
  // (z² − 2.03z + 5.045), |z| = 2.246.
  const Eigen::VectorXcd zeros = roots({real_root(0.9967), pair_at(std::sqrt(0.9996), anti_resonance_hz, T),
                                        quadratic_roots(-1.7, 0.9532), quadratic_roots(-2.03, 5.045)});
  // Poles: (z − 0.796)(z − 0.9969), the pair read as the 212 Hz resonance (printed
  // z² − 2z + 0.9995), (z² − 1.418z + 0.6218), (z² − 1.544z + 0.9635).
  const Eigen::VectorXcd poles = roots({real_root(0.796), real_root(0.9969), pair_at(std::sqrt(0.9995), resonance_hz, T),
                                        quadratic_roots(-1.418, 0.6218), quadratic_roots(-1.544, 0.9635)});
  return Zpk(zeros, poles, kPrintedGain * kSensorMetresPerVolt * gain_scale, TimeBase::discrete(T));
}

Zpk feng_feedback_zpk() {
  using namespace feng;
  const double T = kSampleTimeS;
  return product({pi_controller(kPiGain, kPiZeroHz, T), notch(kResonanceHz, kNotchZeroRadius, kNotchPoleDamping, T),
                  low_pass2(kLowPassHz, kLowPassDamping, T)});
}

AxisModel feng_piezo() {
  using namespace feng;
  const StateSpace plant = to_state_space(feng_plant_zpk(1.0, kResonanceHz, kAntiResonanceHz));
  const StateSpace truth =
      to_state_space(feng_plant_zpk(kTrueGainScale, kTrueResonanceHz, kTrueAntiResonanceHz));
  const StateSpace feedback = to_state_space(feng_feedback_zpk());
  VirtualStageConfig sim{truth, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Constant(1, kNoiseStdM), 3,
                         std::nullopt};
  // Seed 003: the DAC gives 0 … 10 V to the amplifier (gain 10); the model holds about mid-range.
  sim.input_range = InputRange{Eigen::VectorXd::Constant(1, -kInputHalfRangeV), Eigen::VectorXd::Constant(1, kInputHalfRangeV)};
  return AxisModel{"feng-piezo",
                   "Seed 003 eq. 32: identified x axis of a P-561.3CD piezo nanopositioner at 10 kHz, input in V, "
                   "output scaled to metres by the sensor's 10 um/V. The printed pairs z^2 - 2z + 0.9996 (zeros) and "
                   "z^2 - 2z + 0.9995 (poles) are read as the 160 Hz anti-resonance and 212 Hz resonance that the paper "
                   "names (the printed '2' is the rounded 2 r cos(theta)); the literal coefficients would put a pole at "
                   "1.0224, outside the unit circle, contradicting eq. 33 which treats both pairs as stable. NMP zero "
                   "pair z^2 - 2.03z + 5.045 (|z| = 2.246) kept as printed. Feedback: PI + notch at 212 Hz + 2nd-order "
                   "roll-off. True plant: gain +10 %, resonance 210 Hz, anti-resonance 158.5 Hz (1 % below the model: close enough for "
                   "NOILC to converge on a fixed reference, as it did on the paper's rig).",
                   kSampleTimeS,
                   plant,
                   feedback,
                   FeedforwardStructure::kParallel,
                   sim,
                   "V",
                   "m"};
}

}  // namespace fftune
