#include "core/lti/frequency_evaluator.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/lti/conversions.h"

namespace fftune {

namespace {

template <typename Matrix>
bool is_upper_hessenberg(const Matrix& A) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    for (Eigen::Index i = j + 2; i < A.rows(); ++i) {
      if (A(i, j) != 0.0) return false;
    }
  }
  return true;
}

}  // namespace

FrequencyEvaluator::FrequencyEvaluator(const StateSpace& sys) : sys_(sys) {
  if (sys.states() == 0) return;
  if (is_upper_hessenberg(sys.A())) {
    H_ = sys.A();
    QtB_ = sys.B();
    CQ_ = sys.C();
  } else if (is_upper_hessenberg(sys.A().transpose())) {
    // Lower Hessenberg (shift registers, delay chains): the dual system, G(x)ᵀ = Bᵀ (x I − Aᵀ)^{-1} Cᵀ + Dᵀ.
    transposed_ = true;
    H_ = sys.A().transpose();
    QtB_ = sys.C().transpose();
    CQ_ = sys.B().transpose();
  } else {
    // Balanced first (a diagonal similarity by powers of 2, exact): the Householder reduction's
    // rounding is ε‖A‖, which for a realization whose entries span many decades is large against
    // the small ones.
    const StateSpace balanced = balance(sys);
    const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(balanced.A());
    const Eigen::MatrixXd Q = hessenberg.matrixQ();
    H_ = hessenberg.matrixH();  // zeroed below the subdiagonal
    QtB_ = Q.transpose() * balanced.B();
    CQ_ = balanced.C() * Q;
  }
}

Eigen::MatrixXcd FrequencyEvaluator::operator()(std::complex<double> x) const {
  using C = std::complex<double>;
  const Eigen::Index n = H_.rows();
  if (n == 0) return sys_.D().cast<C>();
  // M = x I − H (row-major: the elimination works on rows), X = Qᵀ B.
  RowMajorXcd M = (-H_).cast<C>();
  M.diagonal().array() += x;
  RowMajorXcd X = QtB_.cast<C>();
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    // Column k has one entry below the diagonal, M(k+1, k): pivot between rows k and k+1.
    if (std::abs(M(k + 1, k)) > std::abs(M(k, k))) {
      M.row(k).tail(n - k).swap(M.row(k + 1).tail(n - k));
      X.row(k).swap(X.row(k + 1));
    }
    if (M(k + 1, k) == C(0.0)) continue;
    const C l = M(k + 1, k) / M(k, k);
    M.row(k + 1).tail(n - k - 1) -= l * M.row(k).tail(n - k - 1);
    X.row(k + 1) -= l * X.row(k);
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    if (M(k, k) == C(0.0)) return sys_.evaluate(x);  // exactly singular: the dense LU's answer (∞ at a pole)
  }
  // Back substitution with the upper triangle (plain loops: an Eigen row-times-block product here
  // made a temporary per row).
  const Eigen::Index m = X.cols();
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    for (Eigen::Index j = 0; j < m; ++j) {
      C sum = X(k, j);
      for (Eigen::Index i = k + 1; i < n; ++i) sum -= M(k, i) * X(i, j);
      X(k, j) = sum / M(k, k);
    }
  }
  if (transposed_) return sys_.D().cast<C>() + (CQ_.cast<C>() * X).transpose();
  return sys_.D().cast<C>() + CQ_.cast<C>() * X;
}

}  // namespace fftune
