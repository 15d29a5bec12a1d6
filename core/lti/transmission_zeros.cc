#include "core/lti/transmission_zeros.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <vector>

#include "core/common/error.h"

namespace fftune {

Eigen::VectorXcd transmission_zeros(const StateSpace& sys) {
  FFTUNE_CHECK_ARG(sys.is_square(), "system",
                   "transmission zeros need a square system, got " + std::to_string(sys.outputs()) + " outputs x " +
                       std::to_string(sys.inputs()) + " inputs");
  const int n = sys.states();
  const int m = sys.inputs();
  if (n == 0) return Eigen::VectorXcd(0);
  // Scale inputs and outputs so that B, C are of the size of A.
  const double a_norm = std::max(sys.A().norm(), 1e-300);
  const double b_norm = sys.B().norm();
  const double c_norm = sys.C().norm();
  const double bs = b_norm > 0 ? a_norm / b_norm : 1.0;
  const double cs = c_norm > 0 ? a_norm / c_norm : 1.0;
  Eigen::MatrixXd M(n + m, n + m);
  M.topLeftCorner(n, n) = sys.A();
  M.topRightCorner(n, m) = bs * sys.B();
  M.bottomLeftCorner(m, n) = cs * sys.C();
  M.bottomRightCorner(m, m) = bs * cs * sys.D();
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n + m, n + m);
  N.topLeftCorner(n, n).setIdentity();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> solver;
  solver.compute(M, N, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) throw NumericalFailure("QZ iteration for the transmission zeros did not converge");
  const Eigen::VectorXcd alphas = solver.alphas();
  const Eigen::VectorXd betas = solver.betas();
  std::vector<std::complex<double>> zeros;
  for (Eigen::Index i = 0; i < alphas.size(); ++i) {
    const double b = std::abs(betas(i));
    const double a = std::abs(alphas(i));
    if (b <= 1e-10 * std::max(a, a_norm * 1e-300) || b == 0.0) continue;
    if (a > 1e10 * b * std::max(1.0, a_norm)) continue;
    zeros.push_back(alphas(i) / betas(i));
  }
  Eigen::VectorXcd out(static_cast<Eigen::Index>(zeros.size()));
  for (std::size_t i = 0; i < zeros.size(); ++i) out(static_cast<Eigen::Index>(i)) = zeros[i];
  return out;
}

}  // namespace fftune
