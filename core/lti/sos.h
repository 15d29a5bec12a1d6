#pragma once
/// @file
/// Second-order sections: a causal discrete SISO rational filter as the cascade a real-time target
/// runs,
///   H(z) = g · z^{-delay} · ∏_s (b0_s + b1_s z^{-1} + b2_s z^{-2}) / (1 + a1_s z^{-1} + a2_s z^{-2}),
/// every section in transposed direct form II (two states), the gain applied to the input.
///
/// Why sections: a direct form of order n (one recursion on the coefficients of A) has roots whose
/// sensitivity to a coefficient's rounding grows like 1/∏|p_i − p_j| — a ΔF of order 20 with poles
/// near z = 1 loses most of its digits — while a section's two poles depend only on its own two
/// coefficients.
///
/// Conversion. The sections are computed from the roots of the polynomials, or taken as given
/// from a Zpk, and paired as a filter designer does (MATLAB zp2sos, scipy zpk2sos 'nearest'):
/// repeatedly the pole (pair) nearest the unit circle takes the zero (pair) nearest to it — a
/// complex pole with its conjugate, two real poles together, a complex zero with its conjugate,
/// two real zeros together — and the sections are ordered with the poles farthest from the unit
/// circle first (MATLAB's 'up'), the most resonant section last. Roots exactly at 0 are factors
/// 1 in z^{-1} and are left out; leading zero coefficients of b become `delay`.
///
/// Roots. Eigen's PolynomialSolver (the eigenvalues of the balanced companion matrix,
/// core/lti/polynomial.h) gives the exact roots of a polynomial within ~n·eps·‖c‖ of the given
/// one. That is not enough where roots cluster: a ΔF's slow poles near z = 1 have condition
/// numbers of 1e10 … 1e12, so those eigenvalues are off by 1e-6 … 1e-4, and B/A of sections
/// built on them by as much near ω = 0. So the eigenvalues are refined as simultaneous roots of
/// the given coefficients (Aberth–Ehrlich, in __float128 where the compiler has it, else long
/// double), kept only if that lowers the largest backward error. The sections then hold the
/// roots of the stored coefficients to double precision (backward error ≤ 1e-15).
///
/// Accuracy, measured against the coefficients evaluated in quadruple precision
/// (tests/core/lti/sos_test.cc): H(e^{jω}) of the sections within 2.5e-12 relative of B/A at
/// every frequency, and filtered signals within 2.5e-13 of max |y| — on a resonance at
/// |p| = 0.999, ten poles clustered near z = 1 (where the direct form run in double is off by
/// 6e-4), real roots, and the ΔF the pipeline fits on dai-double-mass (m = 15, n = 1). A multiple
/// root is determined only to eps^{1/k} (k its multiplicity), but the product of its factors —
/// what a section holds — keeps the polynomial's accuracy.
///
/// Assumptions: discrete time; b0 = 1 in every section (the first non-zero coefficient of the
/// numerator is in g); a section with one pole and one zero has b2 = a2 = 0.

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "core/lti/zpk.h"
#include "core/signal/signal.h"

namespace fftune {

/// (b0 + b1 z^{-1} + b2 z^{-2}) / (1 + a1 z^{-1} + a2 z^{-2}).
struct SecondOrderSection {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;
  double a1 = 0.0, a2 = 0.0;
};

/// H(z) = gain · z^{-delay} · ∏ sections.
struct SosFilter {
  double gain = 1.0;
  int delay = 0;  ///< ≥ 0 samples
  std::vector<SecondOrderSection> sections;
  double sample_time_s = 1.0;

  /// H at a point z of the complex plane (z ≠ 0).
  std::complex<double> evaluate(std::complex<double> z) const;
  /// H(e^{j2πfT}).
  Eigen::VectorXcd frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// MATLAB's sos matrix: one row [b0 b1 b2 1 a1 a2] per section (0 × 6 for none).
  Eigen::MatrixXd matrix() const;
  /// The sections' numerator and denominator multiplied out, in ascending powers of z^{-1}
  /// (gain and delay included in the numerator): the same filter as one num/den pair.
  Eigen::VectorXd numerator() const;
  Eigen::VectorXd denominator() const;
  /// Every section's poles strictly inside the unit circle (Jury: |a2| < 1, |a1| < 1 + a2).
  bool is_stable() const;
};

/// From b(z^{-1}) / a(z^{-1}) = (b_0 + b_1 z^{-1} + … + b_m z^{-m}) / (a_0 + a_1 z^{-1} + … + a_n z^{-n}),
/// the convention of DeltaFModel and MATLAB's filter(b, a, x).
/// @throws InvalidArgument("a") if a_0 = 0 or a is empty; ("b") if b is empty; either if not finite.
SosFilter sos_from_polynomials(const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::VectorXd>& a,
                               double sample_time_s);

/// From G(z) = k ∏(z − z_i) / ∏(z − p_i): delay = #poles − #zeros.
/// @throws InvalidArgument("causal") for a continuous-time or improper (more zeros than poles) G.
SosFilter sos_from_zpk(const Zpk& g);

/// From the roots of the factors in z^{-1}: H = gain · z^{-delay} ∏(1 − z_i z^{-1}) / ∏(1 − p_i z^{-1}).
/// Zeros and poles must each be closed under conjugation (to 1e-9 relative); roots at 0 are dropped.
/// @throws InvalidArgument("zeros" | "poles") otherwise; ("delay") if negative.
SosFilter sos_from_roots(const Eigen::Ref<const Eigen::VectorXcd>& zeros, const Eigen::Ref<const Eigen::VectorXcd>& poles,
                         double gain, int delay, double sample_time_s);

/// Causal filtering of each channel, zero initial state: the input delayed by `delay` (zeros in
/// front), times the gain, then through the sections in order, each
///   y = b0 v + s1;  s1 = b1 v − a1 y + s2;  s2 = b2 v − a2 y
/// (exactly these operations in this order: the C export writes the same lines).
/// @throws InvalidArgument("signal") on a sample-time mismatch.
Signal sos_filter(const SosFilter& filter, const Signal& x);
/// The same on one channel's samples (no sample-time check; non-finite values pass through).
Eigen::VectorXd sos_filter(const SosFilter& filter, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace fftune
