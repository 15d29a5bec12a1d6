#pragma once
// Small loops shared by the core/ff tests whose truth is known in closed form.
#include <cmath>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/discretize.h"
#include "core/lti/minimal_realization.h"
#include "core/lti/interconnect.h"
#include "core/lti/transfer_function.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"

namespace fftune::testing {

/// A mass–damper m ÿ + c ẏ = u discretized so that the backward-difference basis of seed 001
/// eq. 6 is its exact inverse: with ψ_v = (1 − z^{-1})/T, ψ_a = ψ_v²,
///   u = (m ψ_a + c ψ_v) y  ⇔  P(z) = 1 / (m ψ_a + c ψ_v) = T² z² / ((m + cT) z² − (2m + cT) z + m),
/// so C_ff = P^{-1} is θ = (c, m, 0, 0) on (velocity, acceleration, jerk, snap) and e = 0.
struct ExactBasisLoop {
  double T = 1e-3, mass = 2.0, damping = 5.0;
  StateSpace plant, feedback;
  Reference reference;
};

inline ExactBasisLoop exact_basis_loop() {
  const double T = 1e-3, mass = 2.0, damping = 5.0;
  Eigen::VectorXd num(3), den(3);
  num << T * T, 0, 0;
  den << mass + damping * T, -(2 * mass + damping * T), mass;
  const StateSpace plant = to_state_space(TransferFunction::discrete(num, den, T));
  // Lead (zero at wc/3, pole at 3 wc), unit loop gain at the 20 Hz crossover: biproper C_fb.
  const double wc = 2 * std::numbers::pi * 20.0;
  const double a = std::exp(-wc / 3 * T), b = std::exp(-wc * 3 * T);
  Eigen::VectorXd kn(2), kd(2);
  kn << 1, -a;
  kd << 1, -b;
  const auto L1 =
      series(to_state_space(TransferFunction::discrete(kn, kd, T)), plant).evaluate(std::polar(1.0, wc * T))(0, 0);
  return ExactBasisLoop{T,
                        mass,
                        damping,
                        plant,
                        to_state_space(TransferFunction::discrete(kn / std::abs(L1), kd, T)),
                        plan_fourth_order({0.01, 0.1, 2.0, 100.0, 1e4, 0.05, 0.2}, T).reference};
}

inline VirtualStage stage_for(const ExactBasisLoop& l, double noise_std) {
  return VirtualStage(VirtualStageConfig{l.plant, l.feedback, FeedforwardStructure::kParallel,
                                         Eigen::VectorXd::Constant(1, noise_std), 1, std::nullopt});
}

/// The reproducible instance of issue 18: a 3.2 kg double mass (595 Hz, ζ 0.061) with an input
/// delay of 1.8 T by 2nd-order Padé at 200 µs, its PI + double lead loop typed as tf
/// coefficients — realized as model_from_json does (companion form, Padé, ZOH, minimal).
inline AxisModel issue18_axis(double feedback_gain = 1.0) {
  const double T = 2e-4;
  const auto plant_s = TransferFunction::continuous(Eigen::Vector2d(456.09642144816615, 13976346.792382639),
                                                    (Eigen::VectorXd(5) << 3.2, 1459.5085486341318, 44724309.73562445, 0, 0).finished());
  const StateSpace plant = minimal_realization(discretize_zoh(series(to_state_space(pade(0.00036, 2)), to_state_space(plant_s)), T));
  Eigen::VectorXd num(6), den(6);
  num << 647232.940307, -593365.596433, -1293073.23997, 1188134.33978, 645861.308544, -594747.732049;
  den << 1.0, -3.36573862853, 4.54690408954, -3.13724488254, 1.1280117737, -0.171932352168;
  const StateSpace feedback = minimal_realization(to_state_space(TransferFunction::discrete(feedback_gain * num, den, T)));
  return AxisModel{"example", "", T, plant, feedback, FeedforwardStructure::kParallel,
                   VirtualStageConfig{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt}, "N", "m"};
}

}  // namespace fftune::testing
