#include <cmath>
#include <numbers>

#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/conversions.h"
#include "core/presets/dai_parameters.h"
#include "core/presets/presets.h"

namespace fftune {

StateSpace dai_continuous_plant() {
  using namespace dai;
  const double m = kMass1Kg + kMass2Kg;
  const double w = 2.0 * std::numbers::pi * kResonanceHz;
  // G0(s) = (1/m) (1/s² − 1/(s² + 2ζω s + ω²)), seed 000 eq. 9, in modal coordinates:
  // rigid-body position/velocity and the flexible mode, y = y_rigid − q.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 1) = 1.0;
  A(2, 3) = 1.0;
  A(3, 2) = -w * w;
  A(3, 3) = -2.0 * kDamping * w;
  Eigen::MatrixXd B(4, 1);
  B << 0.0, 1.0 / m, 0.0, 1.0 / m;
  Eigen::MatrixXd C(1, 4);
  C << 1.0, 0.0, -1.0, 0.0;
  const StateSpace g0 = StateSpace::continuous(A, B, C, Eigen::MatrixXd::Zero(1, 1));
  // Input delay τ = 2.5 T by the 2nd-order Padé approximation of seed 000 eq. 11.
  const StateSpace delay = to_state_space(pade(kDelaySamples * kSampleTimeS, 2));
  return series(delay, g0);
}

StateSpace dai_gc_dis_176hz() {
  using namespace dai;
  Eigen::VectorXcd zeros(3), poles(3);
  zeros << kGcZeros[0], kGcZeros[1], kGcZeros[2];
  poles << kGcPoles[0], kGcPoles[1], kGcPoles[2];
  return to_state_space(Zpk(zeros, poles, kGcGain, TimeBase::discrete(kSampleTimeS)));
}

AxisModel dai_double_mass() {
  const StateSpace plant = discretize_zoh(dai_continuous_plant(), dai::kSampleTimeS);
  const StateSpace feedback = dai_gc_dis_176hz();
  VirtualStageConfig sim{plant, feedback, FeedforwardStructure::kParallel, Eigen::VectorXd::Zero(1), 1, std::nullopt};
  // The paper gives no actuator limit. Chosen: a linear motor of ±2 kN peak, 2.7× the 730 N that
  // trajectory one's 30 m/s² asks of 25 kg (docs/presets.md).
  sim.input_range = InputRange{Eigen::VectorXd::Constant(1, -dai::kForceLimitN), Eigen::VectorXd::Constant(1, dai::kForceLimitN)};
  return AxisModel{
      "dai-double-mass",
      "Seed 000 sec. IV: non-collocated double mass G0(s) = (1/m)(1/s^2 - 1/(s^2 + 2 zeta w s + w^2)), "
      "m1 = 5 kg, m2 = 20 kg, 700 Hz, zeta = 0.03 (eq. 9, Table I); input delay 2.5 T by 2nd-order Pade (eq. 11); "
      "ZOH at T = 200 us. Feedback: the authors' PI + double-lead GcDis176Hz (disturbanceFittingSimulink, "
      "data/dai/gc_dis_176hz.json). True plant = nominal, no noise.",
      dai::kSampleTimeS,
      plant,
      feedback,
      FeedforwardStructure::kParallel,
      sim,
      "N",
      "m"};
}

}  // namespace fftune
