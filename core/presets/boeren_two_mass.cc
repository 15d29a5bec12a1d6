#include <cmath>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/discretize.h"
#include "core/presets/design_helpers.h"
#include "core/presets/presets.h"

namespace fftune {
namespace boeren {

inline constexpr double kSampleTimeS = 1e-3;        ///< 1 kHz, seed 003 "Simulation case"
inline constexpr double kAntiResonanceHz = 16.3;    ///< seed 003
inline constexpr double kResonanceHz = 29.3;        ///< seed 003
inline constexpr double kTotalInertia = 0.1;        ///< J1 + J2 (kg m²), chosen
inline constexpr double kAntiResonanceDamping = 0.02;
inline constexpr double kNoiseStdRad = 0.002;       ///< seed 003
/// The papers give no actuator limit. Chosen: ±10 N m, 3.3× what a 30 rad/s² move asks of
/// J1 + J2 = 0.1 kg m² (docs/presets.md).
inline constexpr double kTorqueLimitNm = 10.0;
// Feedback: lead + PI + roll-off around a 2 Hz crossover, well below the anti-resonance, so
// that the collocated resonance at 29.3 Hz stays ~10 dB below 0 dB.
inline constexpr double kGain = 5.4;                ///< N m / rad
inline constexpr double kLeadZeroHz = 0.7;
inline constexpr double kLeadPoleHz = 6.0;
inline constexpr double kPiZeroHz = 0.3;
inline constexpr double kLowPassHz = 20.0;
inline constexpr double kLowPassDamping = 0.5;

}  // namespace boeren

StateSpace boeren_continuous_plant() {
  using namespace boeren;
  // Collocated two-mass system: motor inertia J1 driven by the torque, load J2 on a shaft of
  // stiffness k and damping c; output the motor angle. Anti-resonance √(k/J2), resonance
  // √(k (J1+J2)/(J1 J2)), so (f_r/f_ar)² = (J1+J2)/J1.
  const double ratio = (kResonanceHz / kAntiResonanceHz) * (kResonanceHz / kAntiResonanceHz);
  const double J1 = kTotalInertia / ratio;
  const double J2 = kTotalInertia - J1;
  const double w_ar = 2.0 * std::numbers::pi * kAntiResonanceHz;
  const double k = J2 * w_ar * w_ar;
  const double c = 2.0 * kAntiResonanceDamping * J2 * w_ar;
  Eigen::MatrixXd A(4, 4);
  A << 0, 1, 0, 0,                       //
      -k / J1, -c / J1, k / J1, c / J1,  //
      0, 0, 0, 1,                        //
      k / J2, c / J2, -k / J2, -c / J2;
  Eigen::MatrixXd B(4, 1);
  B << 0, 1.0 / J1, 0, 0;
  Eigen::MatrixXd C(1, 4);
  C << 1, 0, 0, 0;
  return StateSpace::continuous(A, B, C, Eigen::MatrixXd::Zero(1, 1));
}

AxisModel boeren_two_mass() {
  using namespace boeren;
  using namespace preset_design;
  const double T = kSampleTimeS;
  const StateSpace plant = discretize_zoh(boeren_continuous_plant(), T);
  const Zpk controller = product({Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd(0), kGain, TimeBase::discrete(T)),
                                  lead(kLeadZeroHz, kLeadPoleHz, T), pi_controller(1.0, kPiZeroHz, T),
                                  low_pass2(kLowPassHz, kLowPassDamping, T)});
  const StateSpace feedback = to_state_space(controller);
  VirtualStageConfig sim{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Constant(1, kNoiseStdRad), 7,
                         std::nullopt};
  sim.input_range = InputRange{Eigen::VectorXd::Constant(1, -kTorqueLimitNm), Eigen::VectorXd::Constant(1, kTorqueLimitNm)};
  return AxisModel{"boeren-two-mass",
                   "Seed 003 simulation case (after Boeren et al. 2015): collocated two-mass rotary system, "
                   "J1 + J2 = 0.1 kg m^2 split so that the anti-resonance is 16.3 Hz and the resonance 29.3 Hz, "
                   "ZOH at 1 kHz, measurement noise sigma = 0.002 rad. Feedback: lead + PI + roll-off, crossover "
                   "below the anti-resonance. True plant = nominal (the paper's simulation differs by noise only).",
                   T,
                   plant,
                   feedback,
                   FeedforwardStructure::kParallel,
                   sim,
                   "N m",
                   "rad"};
}

}  // namespace fftune
