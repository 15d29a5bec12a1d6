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

/// The inverse of the cancellable part of a discrete SISO plant, computed in state space — no
/// factored form is formed, so it exists for every plant that has an inverse, however its zpk
/// form would be scaled (issue 18). With r the relative degree of P (its delay included), z_u
/// its n_u uncancellable zeros and B_u(z) = ∏(z − z_u):
///   G_c(z) = z^{-(r + n_u)} P(z)^{-1} B_u(z),
/// causal, proper and stable: its poles are the cancelled zeros of P and r + n_u poles at z = 0.
/// (For P = k B_s B_u / A: G_c = A / (k z^{r+n_u} B_s), seed 003's C_mb up to the delay.)
///
/// Method: a pure delay z^{-k} is factored off exactly (lti/delay.h); the delayed inverse of the
/// rest (inversion/stable_inversion.h: balanced, H(z) = z^{-r} P^{-1}, whose poles are the zeros
/// of P and r poles at 0); the ordered complex Schur form of A_H chooses the uncancellable zeros
/// and gives the real orthonormal basis W_c of the cancelled modes' invariant subspace; with its
/// orthogonal complement, Q = [W_c W_u] makes A_H block upper triangular,
///   Qᵀ A_H Q = [A_cc A_cu; 0 A_uu],   eig(A_uu) = the uncancelled zeros,
/// and with χ_u(z) = det(zI − A_uu) = z^{n_u} + c_1 z^{n_u−1} + … (Faddeev–LeVerrier, n_u small)
/// Cayley–Hamilton makes z^{-n_u} χ_u(z) (zI − A_uu)^{-1} = Σ_{j=1}^{n_u} M_{j−1} z^{-j} a
/// polynomial (M_0 = I, M_j = A_uu M_{j−1} + c_j I), so
///   G_c = H_c(z) b_u(z^{-1}) + [C_c (zI − A_cc)^{-1} A_cu + C_u] Σ_j M_{j−1} B_u z^{-j},
///   b_u(z^{-1}) = z^{-n_u} χ_u(z),  H_c = (A_cc, B_c, C_c, D),
/// is realized with n_u shift states and A_cc: the unstable modes are never realized or run, and
/// only orthogonal transformations touch the model after the delayed inverse (the paper's
/// additive modal split H = H_c + H_u needs V^{-1}, whose condition — 2.4e7 for a triple zero at
/// −1 next to a sampling zero at −0.99 — left F T_c 17 where it should be 1). χ_u is the
/// uncancelled modes' own characteristic polynomial, not one rebuilt from rounded zeros: a triple
/// zero typed into a transfer function's coefficients scatters by 1e-4, and an FIR with the
/// exact −1 cancelled it only to 0.5 %. Conditioning, stated in the result: the dropped
/// ‖A_uc‖/‖A_H‖ of the basis and ‖χ_u(A_uu)‖ (both 0 in exact arithmetic).
///
/// Uncancellable zeros: |z| ≥ radius, and every zero numerically on the unit circle. A zero of
/// multiplicity k scatters to a ring of radius ~ε^{1/k} about its value (Tustin puts the zeros of
/// a controller of relative degree k exactly at z = −1; ZOH puts one at −1 for a double
/// integrator), so the eigenvalues are grouped into clusters (single linkage, 1e-3 relative
/// distance) and a cluster whose mean — far better conditioned than its members — lies within
/// 1e-6 of the circle is one zero on the circle, uncancelled and reported exactly on it (an
/// inverse pole that close to the circle would ring for 10⁶ samples). A cluster whose mean lies
/// within 1e-3 of z = −1 is taken as zeros at −1: besides the exact ones of Tustin and ZOH, the
/// sampling zero of a relative-degree-2 plant sampled fast lies within ~(ωT)² of −1 and joins
/// their cluster, and inverting any of them gives a pole at the Nyquist frequency that rings for
/// thousands of samples. A cluster with a member at |z| ≥ radius is uncancelled whole.
struct CancellableInverse {
  StateSpace causal;                   ///< G_c
  int relative_degree = 0;             ///< r of P
  Eigen::VectorXcd uncancelled_zeros;  ///< z_u as reported (on-circle clusters put exactly on the circle)
  Eigen::VectorXd uncancelled_polynomial;  ///< χ_u = (1, c_1 … c_{n_u}), the one G_c used
  int cancelled_zeros = 0;             ///< zeros of P inverted by G_c
  double plant_gain = 0.0;             ///< the first non-zero Markov parameter of P (its k)
  double dropped_coupling = 0.0;       ///< ‖A_uc‖/‖A_H‖ in the basis Q (0 in exact arithmetic)
  double cayley_hamilton_residual = 0.0;  ///< ‖χ_u(A_uu)‖ / (1 + ‖A_uu‖)^{n_u} (0 in exact arithmetic)
  /// B_u(1) = χ_u(1) (real).
  double uncancelled_at_one() const;
};

/// @param radius zeros with |z| ≥ radius are uncancellable (as factorize_zeros).
/// @throws InvalidArgument("plant") unless discrete and SISO, or if it has no inverse (an output
///         that never responds, a singular decoupling matrix); ("radius") unless 0 < radius;
///         NumericalFailure if the Schur iteration fails.
CancellableInverse cancellable_inverse(const StateSpace& plant, double radius = 1.0);

/// The three inverses of a SISO state-space plant, built on cancellable_inverse (never on a
/// factored form): equal to the zpk versions above where those are computable.
///   NMPZITC = z^{r+n_u} G_c / B_u(1),
///   ZPETC   = z^{r+n_u} G_c B_u(z^{-1}) z^{n_u} / B_u(1)² (the FIR χ_u(z^{-1}) after G_c),
///   ZMETC   = z^{r} G_c / (∏(−z_u) ∏(1 − z^{-1}/z_u)) (stable poles at 1/z_u).
/// The PreviewFilter keeps G_c as its realization; its causal() zpk is for display.
/// @throws as cancellable_inverse; InvalidArgument("plant") — for NMPZITC and ZPETC — when an
///         uncancellable zero lies at z = 1 ("a zero on the unit circle at 0 Hz: its inverse does
///         not exist"), and for ZMETC when one lies on the unit circle (its mirror image would be
///         a pole on the circle). The messages are phrased to follow the plant's name.
PreviewFilter nmpzitc(const StateSpace& plant, double radius = 1.0);
PreviewFilter zpetc(const StateSpace& plant, double radius = 1.0);
PreviewFilter zmetc(const StateSpace& plant, double radius = 1.0);

/// The factored form of a SISO state-space plant, for the zpk overloads and display.
/// @throws InvalidArgument("plant") if it is not SISO; NumericalFailure as to_zpk.
Zpk siso_zpk(const StateSpace& plant);

}  // namespace fftune
