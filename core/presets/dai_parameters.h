#pragma once
/// @file
/// Parameters of the dai-double-mass preset (seed 000 Table I) and the authors' feedback
/// controller GcDis176Hz, copied from data/dai/gc_dis_176hz.json (decoded from
/// disturbanceFittingSimulink/GcDis176Hz.mat, MIT licence, Dai Luyao 2020). The test
/// presets_test.cc reads that JSON file and checks these constants against it.

#include <array>

#include "core/lti/state_space.h"

namespace fftune {
namespace dai {

inline constexpr double kSampleTimeS = 200e-6;  ///< T, seed 000 sec. IV
inline constexpr double kMass1Kg = 5.0;         ///< m1, Table I
inline constexpr double kMass2Kg = 20.0;        ///< m2, Table I
inline constexpr double kResonanceHz = 700.0;   ///< ω_n / 2π, Table I
/// Actuator limit (N): the paper gives none; chosen 2.7× the 730 N trajectory one asks for.
inline constexpr double kForceLimitN = 2000.0;
inline constexpr double kDamping = 0.03;        ///< ζ_n, Table I
inline constexpr double kDelaySamples = 2.5;    ///< τ = 2.5 T, sec. IV

/// GcDis176Hz: k ∏(z − z_i)/∏(z − p_i), T = 0.0002 s (PI zero + two lead pairs).
inline constexpr std::array<double, 3> kGcZeros{0.9756185548183763, 0.9309688442283167, 0.9235990910143906};
inline constexpr std::array<double, 3> kGcPoles{1.0, 0.6565530008200249, 0.6201960487554625};
inline constexpr double kGcGain = 92546192.25543813;

}  // namespace dai

/// Continuous plant of seed 000 eq. 9 with the Padé-approximated input delay (6 states):
/// input force (N), output position (m).
StateSpace dai_continuous_plant();
/// GcDis176Hz as a discrete state-space system (error in m → force in N).
StateSpace dai_gc_dis_176hz();

}  // namespace fftune
