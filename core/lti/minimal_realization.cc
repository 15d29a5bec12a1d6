#include "core/lti/minimal_realization.h"

#include <Eigen/SVD>
#include <algorithm>

#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/interconnect.h"

namespace fftune {
namespace {

/// Orthonormal basis of the smallest A-invariant subspace containing range(B).
Eigen::MatrixXd reachable_basis(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double threshold) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd V(n, 0);
  Eigen::MatrixXd candidates = B;
  for (Eigen::Index iter = 0; iter <= n && V.cols() < n; ++iter) {
    // Orthogonalize the candidates against V, keep the significant directions.
    Eigen::MatrixXd residual = candidates - V * (V.transpose() * candidates);
    residual -= V * (V.transpose() * residual);  // second pass for stability
    if (residual.cols() == 0) break;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(residual, Eigen::ComputeThinU);
    Eigen::Index rank = 0;
    while (rank < svd.singularValues().size() && svd.singularValues()(rank) > threshold) ++rank;
    rank = std::min<Eigen::Index>(rank, n - V.cols());
    if (rank == 0) break;
    Eigen::MatrixXd extended(n, V.cols() + rank);
    extended << V, svd.matrixU().leftCols(rank);
    V = std::move(extended);
    candidates = A * V.rightCols(rank);
  }
  return V;
}

StateSpace project(const StateSpace& sys, const Eigen::MatrixXd& V) {
  return StateSpace(V.transpose() * sys.A() * V, V.transpose() * sys.B(), sys.C() * V, sys.D(), sys.time_base());
}

StateSpace minimal_by_projection(const StateSpace& given, double tol) {
  if (given.states() == 0) return given;
  // The rank decisions are taken on a scale-free problem: the reachable subspace of (A, B) does
  // not change when A or B is multiplied by a scalar, nor under the diagonal similarity of
  // balance(). Thresholds relative to max(‖A‖, ‖B‖, ‖C‖, 1) of the system as given judged every
  // state of a plant with B of 1e-10 (a 1000 kg mass sampled at 50 µs: T²/2m ~ 1e-12) a rounding
  // residue and returned the zero system.
  const StateSpace sys = balance(given);
  const double a = sys.A().norm() > 0.0 ? sys.A().norm() : 1.0;
  const double b = sys.B().norm(), c = sys.C().norm();
  if (b == 0.0 || c == 0.0) return StateSpace::gain(sys.D(), sys.time_base());
  const StateSpace controllable = project(sys, reachable_basis(sys.A() / a, sys.B() / b, tol));
  if (controllable.states() == 0) return StateSpace::gain(sys.D(), sys.time_base());
  const Eigen::MatrixXd W = reachable_basis(controllable.A().transpose() / a, controllable.C().transpose() / c, tol);
  if (W.cols() == 0) return StateSpace::gain(sys.D(), sys.time_base());
  return project(controllable, W);
}

}  // namespace

StateSpace minimal_realization(const StateSpace& sys, double tol) {
  if (!sys.is_siso() || !sys.time_base().is_discrete()) return minimal_by_projection(sys, tol);
  // z^{-k} · rest: the delay stays an exact shift chain, only rest is projected. A zero of rest at
  // z = 0 cancels one delay pole; each is absorbed into rest (rest · z^{-1} one state smaller).
  auto [samples, rest] = factor_delay(sys);
  rest = minimal_by_projection(rest, tol);
  while (samples > 0) {
    StateSpace shifted = minimal_by_projection(series(delay_chain(1, 1, sys.time_base()), rest), tol);
    if (shifted.states() > rest.states()) break;
    rest = std::move(shifted);
    --samples;
  }
  return samples == 0 ? rest : series(delay_chain(samples, 1, sys.time_base()), rest);
}

}  // namespace fftune
