#pragma once
/// @file
/// Small discrete-time building blocks used by the preset controllers (private to presets/).

#include "core/lti/state_space.h"
#include "core/lti/zpk.h"

namespace fftune::preset_design {

/// Complex pair r e^{±jθ} with θ = 2π f T.
Eigen::VectorXcd pair_at(double radius, double frequency_hz, double sample_time_s);
/// Pair of the quadratic z² + a1 z + a0 (its two roots, real or complex).
Eigen::VectorXcd quadratic_roots(double a1, double a0);
/// Concatenation of root vectors.
Eigen::VectorXcd roots(std::initializer_list<Eigen::VectorXcd> parts);
/// Real root as a 1-vector.
Eigen::VectorXcd real_root(double r);

/// Discrete notch: zeros r_z e^{±jθ}, poles r_p e^{±jθ}, unit gain at DC.
Zpk notch(double frequency_hz, double zero_radius, double pole_damping, double sample_time_s);
/// PI: K (z − e^{−2π f_i T})/(z − 1): integral action below f_i, gain K above.
Zpk pi_controller(double gain, double integrator_zero_hz, double sample_time_s);
/// Lead: zero at f_z, pole at f_p (real, e^{−2π f T}), unit gain at high frequency scaled to
/// unit gain at DC.
Zpk lead(double zero_hz, double pole_hz, double sample_time_s);
/// Second-order low-pass with poles e^{(−ζ ± j√(1−ζ²)) 2π f T}, unit DC gain, no finite zeros.
Zpk low_pass2(double frequency_hz, double damping, double sample_time_s);
/// Product of SISO zpk factors.
Zpk product(std::initializer_list<Zpk> factors);

}  // namespace fftune::preset_design
