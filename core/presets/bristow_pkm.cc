#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/presets/design_helpers.h"
#include "core/presets/presets.h"

namespace fftune {
namespace bristow {

inline constexpr double kSampleTimeS = 1.0 / 4000.0;  ///< 4 kHz, seed 002 sec. VI
inline constexpr double kStaticGain = 8.5e-6;         ///< m/V: ~85 um over a 10 V command
inline constexpr double kInputHalfRangeV = 5.0;       ///< 0 … 10 V per actuator, the model about mid-range
// Leg modes (region II) of the nominal model and their damping.
inline constexpr double kModeHz[3] = {450.0, 505.0, 560.0};
inline constexpr double kModeDamping = 0.02;
inline constexpr double kCommonModeHz = 1350.0;       ///< a higher mode seen on all axes
inline constexpr double kCommonModeWeight = 0.08;
inline constexpr double kAmplifierHz = 1500.0;        ///< piezo amplifier bandwidth (first order)
// "True" plant: what the rig really is.
inline constexpr double kTrueModeScale = 0.965;       ///< modes 3.5 % lower
inline constexpr double kTrueDampingScale = 0.9;
inline constexpr double kTrueAmplifierHz = 1350.0;
inline constexpr double kTrueExtraDelayS = 0.35 / 4000.0;  ///< unmodelled 0.35-sample delay
inline constexpr double kTrueCouplingPerturbation = 0.04;
inline constexpr double kNoiseStdM = 10e-9;           ///< ~60 nm machine precision (6 sigma)
// Feedback: static decoupling G(0)^{-1}, then per axis an integrator with roll-off.
inline constexpr double kCrossoverHz = 40.0;
inline constexpr double kLowPassHz = 180.0;

/// Kinematics of the parallel mechanism: X, Y, Z from actuators A, B, C at 120° (strongly
/// coupled, Fig. 3), times kStaticGain.
Eigen::Matrix3d kinematics() {
  Eigen::Matrix3d K;
  K << 1.0, -0.5, -0.5,  //
      0.0, 0.866, -0.866,  //
      0.45, 0.45, 0.45;
  return kStaticGain * K;
}

}  // namespace bristow

StateSpace bristow_continuous_plant(double mode_scale, double damping_scale, double amplifier_hz,
                                    const Eigen::Matrix3d& coupling) {
  using namespace bristow;
  // G(s) = [K diag(h_i(s)) + w h_c(s) K_c] · a(s) I, with h the unit-DC-gain leg modes, h_c a common
  // higher mode, a(s) the amplifier low-pass; the modal form keeps the realization well scaled.
  const double two_pi = 2.0 * std::numbers::pi;
  const int n = 3 * 2 + 2 + 3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 3), C = Eigen::MatrixXd::Zero(3, n);
  // Amplifier states 8..10: v̇ = w_a (u − v).
  const double wa = two_pi * amplifier_hz;
  for (int i = 0; i < 3; ++i) {
    A(8 + i, 8 + i) = -wa;
    B(8 + i, i) = wa;
  }
  // Leg mode i (states 2i, 2i+1) driven by amplifier output i: q̈ = w²(v − q) − 2ζw q̇.
  for (int i = 0; i < 3; ++i) {
    const double w = two_pi * kModeHz[i] * mode_scale;
    const double z = kModeDamping * damping_scale;
    A(2 * i, 2 * i + 1) = 1.0;
    A(2 * i + 1, 2 * i) = -w * w;
    A(2 * i + 1, 2 * i + 1) = -2.0 * z * w;
    A(2 * i + 1, 8 + i) = w * w;
    C.col(2 * i) = coupling.col(i);
  }
  // Common mode (states 6, 7) driven by the sum of the amplifier outputs.
  const double wc = two_pi * kCommonModeHz * mode_scale;
  A(6, 7) = 1.0;
  A(7, 6) = -wc * wc;
  A(7, 7) = -2.0 * kModeDamping * damping_scale * wc;
  for (int i = 0; i < 3; ++i) A(7, 8 + i) = wc * wc / 3.0;
  // It adds a high-frequency contribution with zero DC gain: y += w (h_c − 1)·(mean of v) per
  // axis shape (1, 1, 1); written as C_c q_c − w·mean(v).
  const Eigen::Vector3d shape = kCommonModeWeight * kStaticGain * Eigen::Vector3d(1.0, -0.6, 0.4);
  C.col(6) = shape;
  for (int i = 0; i < 3; ++i) C.col(8 + i) = -shape / 3.0;
  return StateSpace::continuous(A, B, C, Eigen::MatrixXd::Zero(3, 3));
}

namespace {

/// One-sample computational delay on each of m channels.
StateSpace unit_delay(int m, double T) {
  return StateSpace::discrete(Eigen::MatrixXd::Zero(m, m), Eigen::MatrixXd::Identity(m, m),
                              Eigen::MatrixXd::Identity(m, m), Eigen::MatrixXd::Zero(m, m), T);
}

}  // namespace

StateSpace bristow_plant(bool truth) {
  using namespace bristow;
  const double T = kSampleTimeS;
  if (!truth) {
    return series(unit_delay(3, T), discretize_zoh(bristow_continuous_plant(1.0, 1.0, kAmplifierHz, kinematics()), T));
  }
  Eigen::Matrix3d perturbation;
  perturbation << 1.0, 0.6, -0.8,  //
      -0.5, 1.0, 0.7,              //
      0.9, -0.4, 1.0;
  const Eigen::Matrix3d coupling =
      kinematics() + kTrueCouplingPerturbation * kStaticGain * perturbation.cwiseProduct(Eigen::Matrix3d::Ones() * 0.5);
  StateSpace continuous = bristow_continuous_plant(kTrueModeScale, kTrueDampingScale, kTrueAmplifierHz, coupling);
  const StateSpace pade_delay = to_state_space(pade(kTrueExtraDelayS, 2));
  continuous = series(append({pade_delay, pade_delay, pade_delay}), continuous);
  return series(unit_delay(3, T), discretize_zoh(continuous, T));
}

StateSpace bristow_feedback() {
  using namespace bristow;
  using namespace preset_design;
  const double T = kSampleTimeS;
  // Per axis: c(z) = k_i T/(z − 1) · LP2, an integral loop of crossover ~40 Hz on the flat
  // (region I) plant, with the DC decoupling G(0)^{-1} in front.
  const double ki = 2.0 * std::numbers::pi * kCrossoverHz;
  const Zpk axis = product({Zpk(Eigen::VectorXcd(0), real_root(1.0), ki * T, TimeBase::discrete(T)),
                            low_pass2(kLowPassHz, 0.7, T)});
  const StateSpace c = to_state_space(axis);
  const StateSpace decouple = StateSpace::gain(kinematics().inverse(), TimeBase::discrete(T));
  return series(append({c, c, c}), decouple);
}

AxisModel bristow_pkm() {
  using namespace bristow;
  const StateSpace plant = bristow_plant(false);
  const StateSpace truth = bristow_plant(true);
  const StateSpace feedback = bristow_feedback();
  VirtualStageConfig sim{truth, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Constant(3, kNoiseStdM), 11,
                         std::nullopt};
  // 0 … 10 V per actuator (≈ 85 µm, seed 002 sec. VI), the linear model about mid-range.
  sim.input_range = InputRange{Eigen::VectorXd::Constant(3, -kInputHalfRangeV), Eigen::VectorXd::Constant(3, kInputHalfRangeV)};
  return AxisModel{"bristow-pkm",
                   "Seed 002 sec. VI: 3x3 parallel-kinematic piezo stage at 4 kHz (inputs: actuators A, B, C in V; "
                   "outputs X, Y, Z in m). Flat region I (8.5 um/V, strongly coupled kinematics), lightly damped leg "
                   "modes at 450/505/560 Hz and a common mode at 1350 Hz (region II), amplifier roll-off and one sample "
                   "of computational delay (region III). Feedback: static decoupling and per-axis integral control with "
                   "roll-off, about 40 Hz bandwidth. True plant: modes 3.5 % lower and 10 % less damped, slower amplifier, "
                   "coupling perturbed by 4 % and an extra 0.35-sample delay.",
                   kSampleTimeS,
                   plant,
                   feedback,
                   FeedforwardStructure::kParallel,
                   sim,
                   "V",
                   "m"};
}

}  // namespace fftune
