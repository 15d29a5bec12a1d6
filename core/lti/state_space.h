#pragma once
/// @file
/// State-space systems, SISO and MIMO:
///   discrete:   x[k+1] = A x[k] + B u[k],   y[k] = C x[k] + D u[k]
///   continuous: dx/dt  = A x    + B u,      y    = C x    + D u
///
/// | matrix | size  |
/// |--------|-------|
/// | A      | n × n |
/// | B      | n × m |
/// | C      | p × n |
/// | D      | p × m |
/// with n states, m inputs, p outputs. n = 0 (a static gain D) is allowed.

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "core/lti/time_base.h"

namespace fftune {

/// A linear time-invariant system in state-space form.
class StateSpace {
 public:
  /// @throws InvalidArgument("A"|"B"|"C"|"D") on non-finite entries or inconsistent dimensions
  ///         (the message gives the shapes).
  StateSpace(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D, TimeBase time_base);

  static StateSpace discrete(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D,
                             double sample_time_s) {
    return StateSpace(std::move(A), std::move(B), std::move(C), std::move(D), TimeBase::discrete(sample_time_s));
  }
  static StateSpace continuous(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D) {
    return StateSpace(std::move(A), std::move(B), std::move(C), std::move(D), TimeBase::continuous());
  }
  /// A static gain y = D u (no states).
  static StateSpace gain(Eigen::MatrixXd D, TimeBase time_base);

  const Eigen::MatrixXd& A() const noexcept { return A_; }
  const Eigen::MatrixXd& B() const noexcept { return B_; }
  const Eigen::MatrixXd& C() const noexcept { return C_; }
  const Eigen::MatrixXd& D() const noexcept { return D_; }
  const TimeBase& time_base() const noexcept { return time_base_; }

  int states() const noexcept { return static_cast<int>(A_.rows()); }
  int inputs() const noexcept { return static_cast<int>(B_.cols()); }
  int outputs() const noexcept { return static_cast<int>(C_.rows()); }
  bool is_siso() const noexcept { return inputs() == 1 && outputs() == 1; }
  bool is_square() const noexcept { return inputs() == outputs(); }

  /// G(x) = C (xI − A)^{-1} B + D at one point x of the complex plane (p × m), by a dense LU of
  /// (xI − A). For many points use lti/frequency_evaluator.h (one Hessenberg reduction).
  Eigen::MatrixXcd evaluate(std::complex<double> x) const;
  /// G at each frequency f (Hz), x = j2πf or e^{j2πfT}; one p × m matrix per frequency
  /// (FrequencyEvaluator for more than one frequency).
  std::vector<Eigen::MatrixXcd> frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;
  /// SISO shortcut of frequency_response. @throws InvalidArgument if not SISO.
  Eigen::VectorXcd frequency_response_siso(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const;

  /// Eigenvalues of A.
  Eigen::VectorXcd poles() const;
  /// True iff all poles are strictly stable (|λ| < 1, or Re λ < 0).
  bool is_stable() const;
  /// Static gain G(1) (discrete) or G(0) (continuous), p × m. Where xI − A is singular (a pole
  /// at that point, e.g. an integrator) the entries are +inf.
  Eigen::MatrixXd dc_gain() const;

  /// k-th Markov parameter: D for k = 0, C A^{k−1} B for k ≥ 1 (discrete impulse response).
  Eigen::MatrixXd markov_parameter(int k) const;
  /// Relative degree of each output i: the smallest k with row i of the k-th Markov parameter
  /// non-zero (relative to tol · scale). −1 for an output that never responds (within n + 1 steps).
  Eigen::VectorXi relative_degrees(double tol = 1e-12) const;
  /// SISO relative degree. @throws InvalidArgument if not SISO.
  int relative_degree(double tol = 1e-12) const;

 private:
  Eigen::MatrixXd A_, B_, C_, D_;
  TimeBase time_base_;
};

}  // namespace fftune
