#include "core/lti/spectral_split.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Jacobi>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <limits>
#include <vector>

#include "core/common/error.h"

namespace fftune {
namespace {

using Complex = std::complex<double>;

/// Swaps the adjacent diagonal entries k, k+1 of the upper-triangular T (complex Schur form),
/// updating the unitary U so that A = U T U^* still holds.
void swap_adjacent(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U, Eigen::Index k) {
  const Complex t11 = T(k, k);
  const Complex t22 = T(k + 1, k + 1);
  // G's first column is the eigenvector (t12, t22 − t11) of the 2 × 2 block for t22.
  Eigen::JacobiRotation<Complex> G;
  G.makeGivens(T(k, k + 1), t22 - t11);
  T.applyOnTheLeft(k, k + 1, G.adjoint());
  T.applyOnTheRight(k, k + 1, G);
  U.applyOnTheRight(k, k + 1, G);
  T(k, k) = t22;
  T(k + 1, k + 1) = t11;
  T(k + 1, k) = 0.0;
}

/// Orthonormal real basis of the invariant subspace of the Schur form (T, U) for the flagged
/// eigenvalues (T's diagonal order): swaps the flagged ones to the front (T, U are copies).
Eigen::MatrixXd flagged_subspace(Eigen::MatrixXcd T, Eigen::MatrixXcd U, std::vector<char> select) {
  const Eigen::Index n = T.rows();
  Eigen::Index placed = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!select[static_cast<std::size_t>(k)]) continue;
    for (Eigen::Index j = k; j > placed; --j) {
      swap_adjacent(T, U, j - 1);
      std::swap(select[static_cast<std::size_t>(j - 1)], select[static_cast<std::size_t>(j)]);
    }
    ++placed;
  }
  const Eigen::Index k = placed;
  if (k == 0) return Eigen::MatrixXd(n, 0);
  // Real basis of span(U[:, :k]): the span is real, so [Re U1, Im U1] has rank k.
  Eigen::MatrixXd both(n, 2 * k);
  both.leftCols(k) = U.leftCols(k).real();
  both.rightCols(k) = U.leftCols(k).imag();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(both, Eigen::ComputeThinU);
  const auto& sv = svd.singularValues();
  // A real subspace of dimension k: the (k+1)-th singular value is at rounding level.
  if (sv.size() > k && sv(k) > 1e-6 * sv(0)) {
    throw NumericalFailure("the selected modes are not closed under complex conjugation: their invariant subspace is not real");
  }
  return svd.matrixU().leftCols(k);
}

struct Schur {
  Eigen::MatrixXcd T, U;
};

Schur complex_schur(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(A.cast<Complex>());
  if (schur.info() != Eigen::Success) throw NumericalFailure("complex Schur decomposition did not converge");
  return {schur.matrixT(), schur.matrixU()};
}

}  // namespace

Eigen::MatrixXd invariant_subspace_by_modulus(const Eigen::Ref<const Eigen::MatrixXd>& A, double radius, bool inner) {
  const Eigen::Index n = A.rows();
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Schur s = complex_schur(A);
  // Decide the selection once from the original eigenvalues (swaps perturb them by rounding).
  std::vector<char> select(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double m = std::abs(s.T(i, i));
    select[static_cast<std::size_t>(i)] = inner ? m <= radius : m > radius;
  }
  return flagged_subspace(s.T, s.U, std::move(select));
}

Eigen::MatrixXd invariant_subspace(const Eigen::Ref<const Eigen::MatrixXd>& A, const ModeSelection& choose) {
  const Eigen::Index n = A.rows();
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Schur s = complex_schur(A);
  std::vector<char> selected = choose(s.T.diagonal());
  if (static_cast<Eigen::Index>(selected.size()) != n) throw std::logic_error("invariant_subspace: one flag per eigenvalue expected");
  return flagged_subspace(s.T, s.U, std::move(selected));
}

ModulusSplit split_by_modulus(const StateSpace& sys, double radius, double tolerance) {
  FFTUNE_CHECK_ARG(radius > 0.0 && std::isfinite(radius), "radius", "must be finite and > 0");
  FFTUNE_CHECK_ARG(tolerance >= 0.0 && tolerance < radius, "tolerance", "must be >= 0 and below the radius");
  const int n = sys.states();
  const TimeBase tb = sys.time_base();
  const Eigen::VectorXcd eig = sys.poles();
  int marginal = 0;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (std::abs(std::abs(eig(i)) - radius) <= std::max(tolerance, 1e-6)) ++marginal;
  }
  const Eigen::MatrixXd W_in = invariant_subspace_by_modulus(sys.A(), radius + tolerance, true);
  const Eigen::MatrixXd W_out = invariant_subspace_by_modulus(sys.A(), radius + tolerance, false);
  const Eigen::Index ni = W_in.cols();
  const Eigen::Index no = W_out.cols();
  if (ni + no != n) throw NumericalFailure("invariant subspaces do not add up to the state dimension");
  Eigen::MatrixXd V(n, n);
  V << W_in, W_out;
  double condition = 1.0;
  Eigen::MatrixXd Vinv = Eigen::MatrixXd::Identity(n, n);
  if (n > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(V);
    const auto& s = svd.singularValues();
    condition = s(n - 1) > 0 ? s(0) / s(n - 1) : std::numeric_limits<double>::infinity();
    if (!(condition < 1e12)) throw NumericalFailure("stable and unstable invariant subspaces are numerically dependent");
    Vinv = V.partialPivLu().inverse();
  }
  const Eigen::MatrixXd At = Vinv * sys.A() * V;
  const Eigen::MatrixXd Bt = Vinv * sys.B();
  const Eigen::MatrixXd Ct = sys.C() * V;
  ModulusSplit split{
      StateSpace(At.topLeftCorner(ni, ni), Bt.topRows(ni), Ct.leftCols(ni), sys.D(), tb),
      StateSpace(At.bottomRightCorner(no, no), Bt.bottomRows(no), Ct.rightCols(no),
                 Eigen::MatrixXd::Zero(sys.outputs(), sys.inputs()), tb),
      marginal, condition};
  return split;
}

}  // namespace fftune
