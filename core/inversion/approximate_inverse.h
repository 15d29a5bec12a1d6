#pragma once
/// @file
/// Classical approximate inverses of SISO discrete plants with non-minimum-phase zeros
/// (cited by seed 000 sec. I/III and seed 003 eq. 15–16): ZPETC (Tomizuka 1987), ZMETC
/// (Butterworth, Pao, Abramovitch 2008) and NMPZITC (zeros ignored, DC gain matched), and the
/// factorization B(z) = B_s(z) B_u(z) they rest on.

#include <Eigen/Core>

#include "core/lti/state_space.h"
#include "core/lti/zpk.h"
#include "core/signal/preview_filter.h"

namespace fftune {

/// P(z) = k · B_s(z) B_u(z) / A(z) with monic B_s (zeros |z| < radius), monic B_u (zeros
/// |z| ≥ radius, "uncancellable") and monic A (all poles).
struct ZeroFactorization {
  Eigen::VectorXcd stable_zeros;    ///< roots of B_s
  Eigen::VectorXcd unstable_zeros;  ///< roots of B_u
  Eigen::VectorXcd poles;           ///< roots of A
  double gain;                      ///< k
  int relative_degree;              ///< #poles − #zeros
  double sample_time_s;
};

/// @param radius zeros with |z| ≥ radius are uncancellable (1 for non-minimum-phase zeros; a
///        value below 1, e.g. 0.95, also excludes lightly damped zeros near the unit circle).
/// @throws InvalidArgument("plant") unless discrete, SISO and with a non-zero gain;
///         ("radius") unless 0 < radius.
ZeroFactorization factorize_zeros(const Zpk& plant, double radius = 1.0);

/// NMPZITC: F = A / (k B_s B_u(1)); F P = B_u(z)/B_u(1): unit DC gain, phase and gain error.
PreviewFilter nmpzitc(const Zpk& plant, double radius = 1.0);
/// ZPETC: F = A B_u(z^{-1}) / (k B_s B_u(1)^2); F P = B_u(z) B_u(z^{-1}) / B_u(1)^2 is real
/// (zero phase error) with unit DC gain.
PreviewFilter zpetc(const Zpk& plant, double radius = 1.0);
/// ZMETC: the uncancellable zeros mirrored into the unit circle, F = A / (k B_s B_u*(z)) with
/// B_u*(z) = ∏(1 − z_u z); |F P| = 1 at every frequency (zero magnitude error), unit DC gain.
PreviewFilter zmetc(const Zpk& plant, double radius = 1.0);

/// The same three inverses of a SISO state-space plant (via its zpk form).
/// @throws InvalidArgument("plant") if it is not SISO.
Zpk siso_zpk(const StateSpace& plant);

}  // namespace fftune
