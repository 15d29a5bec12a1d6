#include "core/lti/transmission_zeros.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/lti/polynomial.h"

namespace fftune {

Eigen::VectorXcd transmission_zeros(const StateSpace& sys) {
  FFTUNE_CHECK_ARG(sys.is_square(), "system",
                   "transmission zeros need a square system, got " + std::to_string(sys.outputs()) + " outputs x " +
                       std::to_string(sys.inputs()) + " inputs");
  const int n = sys.states();
  const int m = sys.inputs();
  if (n == 0) return Eigen::VectorXcd(0);
  // Scale inputs and outputs so that B, C are of the size of A (of 1 when A = 0: a static
  // state, as in a PD's realization (40000 z − 38000)/z, where scaling to 1e-300 underflowed
  // bs·cs·D to 0 and lost the zero).
  const double a_norm = sys.A().norm() > 0.0 ? sys.A().norm() : 1.0;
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

Eigen::VectorXcd smallest_conjugate_closed(const Eigen::VectorXcd& computed, Eigen::Index count) {
  FFTUNE_CHECK_ARG(count >= 0 && count <= computed.size(), "count",
                   "must be in [0, " + std::to_string(computed.size()) + "], got " + std::to_string(count));
  // None to keep: whatever QZ returned (for a badly scaled system, values that are not even
  // conjugate-closed) is dropped whole.
  if (count == 0) return Eigen::VectorXcd(0);
  // sort_conjugate_pairs: the real roots first (imaginary part exactly 0), then the pairs (r, conj r).
  const Eigen::VectorXcd sorted = sort_conjugate_pairs(computed, "zeros");
  std::vector<std::complex<double>> reals, pairs;  // pairs: the member with Im > 0
  for (Eigen::Index i = 0; i < sorted.size(); ++i) {
    if (sorted(i).imag() == 0.0) reals.push_back(sorted(i));
    else if (sorted(i).imag() > 0.0) pairs.push_back(sorted(i));
  }
  const auto by_magnitude = [](std::complex<double> a, std::complex<double> b) { return std::abs(a) < std::abs(b); };
  std::stable_sort(reals.begin(), reals.end(), by_magnitude);
  std::stable_sort(pairs.begin(), pairs.end(), by_magnitude);
  // a real roots and (count − a)/2 pairs, each the smallest of their kind; of the feasible a, the
  // one whose kept magnitudes, in ascending order, are lexicographically smallest (it keeps the
  // smallest roots, which are the true ones, before it minds the largest kept).
  Eigen::Index best_reals = -1;
  std::vector<double> best;
  const auto n_reals = static_cast<Eigen::Index>(reals.size()), n_pairs = static_cast<Eigen::Index>(pairs.size());
  for (Eigen::Index a = std::min(count, n_reals); a >= 0; --a) {
    const Eigen::Index b = (count - a) / 2;
    if ((count - a) % 2 != 0 || b > n_pairs) continue;
    std::vector<double> magnitudes;
    for (Eigen::Index j = 0; j < a; ++j) magnitudes.push_back(std::abs(reals[static_cast<std::size_t>(j)]));
    for (Eigen::Index j = 0; j < b; ++j) magnitudes.insert(magnitudes.end(), 2, std::abs(pairs[static_cast<std::size_t>(j)]));
    std::sort(magnitudes.begin(), magnitudes.end());
    if (best_reals < 0 || magnitudes < best) {
      best_reals = a;
      best = std::move(magnitudes);
    }
  }
  if (best_reals < 0) {
    throw NumericalFailure("no conjugate-closed set of " + std::to_string(count) + " zeros among the " +
                           std::to_string(computed.size()) + " computed (" + std::to_string(n_reals) + " real, " +
                           std::to_string(n_pairs) + " complex pairs)");
  }
  std::vector<std::complex<double>> kept(reals.begin(), reals.begin() + best_reals);
  for (Eigen::Index j = 0; j < (count - best_reals) / 2; ++j) {
    kept.push_back(pairs[static_cast<std::size_t>(j)]);
    kept.push_back(std::conj(pairs[static_cast<std::size_t>(j)]));
  }
  return sort_conjugate_pairs(Eigen::Map<const Eigen::VectorXcd>(kept.data(), count), "zeros");
}

}  // namespace fftune
