#include "core/inversion/stable_inversion.h"

#include <Eigen/LU>

#include "core/common/error.h"
#include "core/lti/conversions.h"
#include "core/lti/spectral_split.h"
#include "core/signal/filter.h"

namespace fftune {
namespace {

std::string describe_degrees(const Eigen::VectorXi& r) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < r.size(); ++i) out += (i ? ", " : "") + std::to_string(r(i));
  return out + "]";
}

}  // namespace

DelayedInverse delayed_inverse(const StateSpace& plant_in) {
  FFTUNE_CHECK_ARG(plant_in.time_base().is_discrete(), "plant", "stable inversion needs a discrete-time plant");
  FFTUNE_CHECK_ARG(plant_in.is_square(), "plant",
                   "must be square to invert, got " + std::to_string(plant_in.outputs()) + " outputs x " +
                       std::to_string(plant_in.inputs()) + " inputs");
  // Balance first: sampled plants of relative degree > 1 have CB of order T² while |C||B| is
  // of order T; in a balanced basis the decoupling matrix is not a small difference of large
  // terms and the inverse keeps its zeros (e.g. the double zero at z = 1 of a rigid body).
  const StateSpace plant = balance(plant_in);
  const int n = plant.states();
  const int p = plant.outputs();
  const Eigen::VectorXi r = plant.relative_degrees();
  for (int i = 0; i < p; ++i) {
    FFTUNE_CHECK_ARG(r(i) >= 0, "plant", "output " + std::to_string(i) + " does not respond to any input: no inverse");
  }
  Eigen::MatrixXd M(p, p);
  Eigen::MatrixXd N(p, n);
  for (int i = 0; i < p; ++i) {
    if (r(i) == 0) {
      M.row(i) = plant.D().row(i);
      N.row(i) = plant.C().row(i);
    } else {
      Eigen::RowVectorXd cAk = plant.C().row(i);  // c_i A^{k}
      for (int k = 1; k < r(i); ++k) cAk = cAk * plant.A();
      M.row(i) = cAk * plant.B();
      N.row(i) = cAk * plant.A();
    }
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  FFTUNE_CHECK_ARG(lu.isInvertible() && lu.rcond() > 1e-12, "plant",
                   "decoupling matrix (rows c_i A^(r_i-1) B, relative degrees " + describe_degrees(r) +
                       ") is singular: the plant has no delayed inverse of this form");
  const Eigen::MatrixXd Minv = lu.inverse();
  const Eigen::MatrixXd Ai = plant.A() - plant.B() * Minv * N;
  const Eigen::MatrixXd Bi = plant.B() * Minv;
  const Eigen::MatrixXd Ci = -Minv * N;
  return DelayedInverse{balance(StateSpace(Ai, Bi, Ci, Minv, plant.time_base())), r};
}

StableInverse stable_inverse(const StateSpace& plant) {
  const DelayedInverse delayed = delayed_inverse(plant);
  const ModulusSplit split = split_by_modulus(delayed.filter, 1.0);
  const StateSpace& us = split.outer;
  const int nu = us.states();
  Eigen::MatrixXd A_nt(nu, nu), B_nt(nu, us.inputs()), C_nt(us.outputs(), nu), D_nt(us.outputs(), us.inputs());
  if (nu > 0) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(us.A());  // |λ| > 1, so A_us is invertible
    const Eigen::MatrixXd Ainv = lu.inverse();
    A_nt = Ainv;
    B_nt = Ainv * us.B();
    C_nt = -us.C() * Ainv;
    D_nt = -us.C() * Ainv * us.B();
  } else {
    D_nt.setZero();
  }
  return StableInverse{split.inner, StateSpace(A_nt, B_nt, C_nt, D_nt, plant.time_base()), delayed.preview_steps, nu,
                       split.marginal_modes};
}

Signal apply_stable_inverse(const StableInverse& inverse, const Signal& theta, SignalExtension extension) {
  FFTUNE_CHECK_ARG(theta.channels() == inverse.preview_steps.size(), "signal",
                   "has " + std::to_string(theta.channels()) + " channels but the plant has " +
                       std::to_string(inverse.preview_steps.size()) + " outputs");
  const Eigen::Index N = theta.length();
  if (extension == SignalExtension::kZero || N == 0) {
    const Signal shifted = shift_forward(theta, inverse.preview_steps);
    Signal causal = filter_causal(inverse.causal, shifted);
    if (inverse.anticausal.states() == 0) return causal;
    Eigen::MatrixXd zeta = std::move(causal).release_samples();
    zeta += filter_anticausal(inverse.anticausal, shifted).samples();
    return Signal(std::move(zeta), theta.sample_time_s());
  }
  // θ = θ_end 1(k ≥ 0) + δθ, δθ zero beyond the end; shifting the held part changes nothing.
  const Eigen::RowVectorXd end = theta.samples().row(N - 1);
  const Signal delta(theta.samples().rowwise() - end, theta.sample_time_s());
  const Eigen::MatrixXd shifted = shift_forward(delta, inverse.preview_steps).samples().rowwise() + end;
  Eigen::MatrixXd zeta = filter_causal(inverse.causal, Signal(shifted, theta.sample_time_s())).release_samples();
  if (inverse.anticausal.states() > 0) {
    const Eigen::MatrixXd shifted_delta = shifted.rowwise() - end;
    zeta += filter_anticausal(inverse.anticausal, Signal(shifted_delta, theta.sample_time_s())).samples();
    const Eigen::MatrixXd dc = inverse.anticausal.evaluate(1.0).real();  // C (I − A)^{-1} B + D
    zeta.rowwise() += (dc * end.transpose()).transpose();
  }
  return Signal(std::move(zeta), theta.sample_time_s());
}

}  // namespace fftune
