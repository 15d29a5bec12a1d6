#pragma once
/// @file
/// Conversions between the SISO forms (TransferFunction, Zpk) and StateSpace.
///
/// Numerical choices, stated once here:
///  - TransferFunction → StateSpace: controllable canonical (companion) form, then a diagonal
///    similarity balancing (powers of two, exact) so that the realization is not badly scaled;
///    no root finding, so the coefficients map exactly.
///  - Zpk → StateSpace: a cascade of real first- and second-order sections (poles paired with
///    zeros nearest to them), the well-conditioned choice for high orders and clustered poles.
///  - StateSpace → Zpk: poles = eig(A), zeros = transmission zeros (QZ), gain = first non-zero
///    Markov parameter.
///  - StateSpace → TransferFunction: den = ∏(x − λ_i(A)), num from det(xI − A + BC) − det(xI − A)
///    (plus D·den); accurate for low and moderate orders.

#include <string>

#include "core/lti/state_space.h"
#include "core/lti/transfer_function.h"
#include "core/lti/zpk.h"

namespace fftune {

/// @throws InvalidArgument("num") for an improper transfer function (deg num > deg den), or if
///         the transfer function carries an input delay (approximate it first, lti/discretize.h).
StateSpace to_state_space(const TransferFunction& tf);
/// @throws InvalidArgument("zeros") if there are more zeros than poles (improper).
StateSpace to_state_space(const Zpk& zpk);

/// Factored form of a transfer function (roots of num and den, gain num[0]/den[0]).
/// @throws InvalidArgument if the transfer function carries an input delay.
Zpk to_zpk(const TransferFunction& tf);
/// Relative error allowed between the frequency responses of to_zpk's result and its state space.
inline constexpr double kZpkCheckTolerance = 1e-6;

/// SISO state space to zpk. A discrete system's structural delay z^{-k} (lti/delay.h
/// factor_delay) gives k poles at exactly z = 0. Of the rest: poles = eigenvalues of A, zeros =
/// the n − r smallest finite transmission zeros (conjugate pairs kept whole), gain = the first
/// nonzero Markov parameter C A^{r−1} B. The rest's form is checked against its state space's frequency response at 16
/// frequencies (relative error ≤ kZpkCheckTolerance where the response is not ~0 or infinite).
/// The factored form is for display: computations use the state space (issue 18; a T_c whose
/// zeros cannot be shown to 1e-6 still has a perfectly good state-space inverse).
/// @throws InvalidArgument("system") if not SISO; NumericalFailure if the check fails (a model
///         too badly scaled for its relative degree or zeros to be computed); factored_form
///         is the variant that reports instead of throwing.
Zpk to_zpk(const StateSpace& ss);

/// to_zpk's result with its check as a value: never throws for an unverified form (only for a
/// MIMO system or a failed eigen solve), so that a display can show the factored form and say
/// that it is approximate.
struct FactoredForm {
  Zpk zpk;
  double relative_error = 0.0;  ///< worst relative error of zpk against the state space on the check grid
  double worst_frequency_hz = 0.0;
  bool verified = true;         ///< relative_error ≤ kZpkCheckTolerance and the relative degree determined
  std::string problem;          ///< why not verified, in to_zpk's words; empty when verified
};
/// @throws InvalidArgument("system") if not SISO.
FactoredForm factored_form(const StateSpace& ss);

/// Expanded polynomials of a zpk.
TransferFunction to_transfer_function(const Zpk& zpk);
/// SISO state space to transfer function. @throws InvalidArgument("system") if not SISO.
TransferFunction to_transfer_function(const StateSpace& ss);

/// Diagonal similarity balancing T^{-1} A T, T^{-1} B, C T with T = diag(2^k) (Parlett–Reinsch on
/// the matrix [A B; C 0]); input/output behaviour is unchanged exactly (up to rounding of powers
/// of two, i.e. not at all).
StateSpace balance(const StateSpace& ss);

}  // namespace fftune
