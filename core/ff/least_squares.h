#pragma once
/// @file
/// Linear least squares min ‖A x − b‖₂ by column-pivoted Householder QR of the column-scaled
/// regressor (never the normal equations, STYLE.md), with the diagnostics a user needs to trust
/// a fitted feedforward: residual, parameter standard errors and the condition number.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace fftune {

/// | field | size | meaning |
/// |-------|------|---------|
/// | coefficients | p | x̂ |
/// | standard_errors | p | σ̂ √((AᵀA)^{-1})_ii with σ̂² = ‖b − A x̂‖² / (N − p) (∞ if N = p) |
/// | residual | N | b − A x̂ |
struct LeastSquaresFit {
  Eigen::VectorXd coefficients;
  Eigen::VectorXd standard_errors;
  Eigen::VectorXd residual;
  double residual_rms = 0.0;    ///< ‖b − A x̂‖ / √N
  double target_rms = 0.0;      ///< ‖b‖ / √N
  /// 2-norm condition number of A with its columns scaled to unit norm (what limits the
  /// accuracy of x̂; the scaling removes the units, e.g. m/s² against m/s⁴).
  double condition_number = 0.0;
  /// 2-norm condition number of A as given.
  double raw_condition_number = 0.0;
};

/// Solves min ‖A x − b‖₂.
/// @param column_names one name per column of A, used in errors.
/// @param field the argument named in errors about A (e.g. "reference" when A is built from it).
/// @throws InvalidArgument(field) for N < p, non-finite entries, or a rank-deficient A: the
///         message names the column(s) that are (numerically, scaled condition > 1e12) linear
///         combinations of the others; InvalidArgument("target") for a size mismatch or
///         non-finite b.
LeastSquaresFit least_squares(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                              const std::vector<std::string>& column_names, const std::string& field);

/// The basic instrumental-variable estimate (seed 001 eq. 16–17, Söderström & Stoica):
///   x̂ = (Zᵀ Φ)^{-1} Zᵀ b,   Z, Φ: N × p,
/// solved by column-pivoted QR of the column-scaled p × p matrix ZᵀΦ. standard_errors are the
/// asymptotic σ̂ √diag((ZᵀΦ)^{-1} ZᵀZ (ΦᵀZ)^{-1}) with σ̂² = ‖b − Φ x̂‖² / (N − p);
/// condition_number is that of the scaled ZᵀΦ.
/// @throws InvalidArgument(field) for N < p, a size mismatch, non-finite entries, or a singular
///         ZᵀΦ (instruments uncorrelated with a regressor column, named in the message).
LeastSquaresFit instrumental_variable(const Eigen::Ref<const Eigen::MatrixXd>& Z, const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                                      const Eigen::Ref<const Eigen::VectorXd>& b, const std::vector<std::string>& column_names,
                                      const std::string& field);

}  // namespace fftune
