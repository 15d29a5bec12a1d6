#pragma once
/// @file
/// A system's transfer function at many points of the complex plane: the Bode plots, loop
/// margins and ILC convergence predictions evaluate one model at hundreds to thousands of
/// frequencies. One O(n³) reduction, then O(n² (m + p)) per point instead of a fresh O(n³)
/// LU factorization (Laub 1981, "Efficient multivariable frequency response computations",
/// IEEE TAC 26(2)):
///   A = Q H Qᵀ, H upper Hessenberg, Q orthogonal (Householder; Eigen::HessenbergDecomposition),
///   G(x) = C Q (x I − H)^{-1} Qᵀ B + D,
/// A balanced first by a diagonal similarity (lti/conversions.h balance): without it the
/// reduction's rounding, ε‖A‖, was 16 % of the response of bristow-pkm's loop at 488 Hz.
/// (x I − H) X = Qᵀ B is solved by Gaussian elimination that pivots between the two rows a
/// Hessenberg column has below its diagonal. Both steps are backward stable (the growth factor of
/// Hessenberg elimination with partial pivoting is at most n), as is the dense LU of
/// StateSpace::evaluate, which stays the single-point path and this one's test oracle.
/// An A that is already upper Hessenberg (companion forms) is used as it is (Q = I), and a lower
/// Hessenberg one (shift registers, delay chains) through the dual system Aᵀ, Cᵀ, Bᵀ: structured
/// realizations keep their exact zeros. Where the elimination meets an exactly zero pivot (x
/// exactly at a pole of a structured realization), the dense LU of the original (x I − A)
/// answers instead, so that the result is what StateSpace::evaluate gives.

#include <Eigen/Core>
#include <complex>

#include "core/lti/state_space.h"

namespace fftune {

class FrequencyEvaluator {
 public:
  /// Reduces A to Hessenberg form once (the system is copied; the evaluator does not refer to it).
  explicit FrequencyEvaluator(const StateSpace& sys);

  /// G(x) (p × m). At a pole, entries are infinite or NaN, as with StateSpace::evaluate.
  Eigen::MatrixXcd operator()(std::complex<double> x) const;
  /// G at the frequency f (Hz): x = j2πf, or e^{j2πfT} in discrete time.
  Eigen::MatrixXcd at_frequency(double frequency_hz) const { return (*this)(sys_.time_base().frequency_point(frequency_hz)); }

 private:
  using RowMajorXcd = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  StateSpace sys_;       // D, and the dense LU at an exactly zero pivot
  bool transposed_ = false;  // H is Aᵀ (A lower Hessenberg): the result is transposed
  Eigen::MatrixXd H_;   // Qᵀ A Q, upper Hessenberg (entries below the subdiagonal are exactly 0)
  Eigen::MatrixXd QtB_;  // Qᵀ B
  Eigen::MatrixXd CQ_;   // C Q
};

}  // namespace fftune
