#include "core/ff/iv_tuning.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/checks.h"
#include "core/common/format.h"
#include "core/ff/loop_inverse.h"

namespace fftune {
namespace {

// (ZᵀΦ)^{-1} by column-pivoted QR of the column-scaled product (the fit has already rejected a
// singular one).
Eigen::MatrixXd inverse_of_product(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Phi) {
  const Eigen::Index p = Z.cols();
  Eigen::VectorXd sz(p), sp(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    sz(j) = 1.0 / Z.col(j).norm();
    sp(j) = 1.0 / Phi.col(j).norm();
  }
  const Eigen::MatrixXd M = sz.asDiagonal() * (Z.transpose() * Phi) * sp.asDiagonal();
  return sp.asDiagonal() * Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(M).inverse() * sz.asDiagonal();
}

}  // namespace

std::string to_string(BasisEstimator estimator) {
  return estimator == BasisEstimator::kInstrumentalVariable ? "instrumental_variable" : "least_squares";
}

void validate(const IvSettings& settings) {
  validate(BasisSpec{settings.terms, BasisAlignment::kBackwardDifference}, "terms");
  FFTUNE_CHECK_ARG(settings.bootstrap_iterations >= 1 && settings.bootstrap_iterations <= 100, "bootstrap_iterations",
                   "must be 1…100, got " + std::to_string(settings.bootstrap_iterations));
  FFTUNE_CHECK_ARG(settings.bootstrap_tolerance >= 0.0 && settings.bootstrap_tolerance < 1.0, "bootstrap_tolerance",
                   "must be in [0, 1)");
}

IvUpdate iv_update(const StateSpace& feedback, const Eigen::Ref<const Eigen::VectorXd>& theta, const Signal& r, const Signal& y,
                   const Signal& e, const IvSettings& settings) {
  validate(settings);
  const double T = feedback.time_base().sample_time_s();
  FFTUNE_CHECK_ARG(theta.size() == static_cast<Eigen::Index>(settings.terms.size()), "theta",
                   "expected " + std::to_string(settings.terms.size()) + " parameters, got " + std::to_string(theta.size()));
  require_finite(theta, "theta");
  for (const auto& [s, name] : {std::pair{&r, "r"}, std::pair{&y, "y"}, std::pair{&e, "e"}}) {
    FFTUNE_CHECK_ARG(s->channels() == 1, name, "IV tuning is SISO: one channel expected");
    require_sample_time(*s, T, name);
  }
  require_compatible(r, y, "y");
  require_compatible(r, e, "e");
  std::vector<std::string> names;
  for (BasisTerm t : settings.terms) names.push_back(to_string(t));

  const StateSpace C_ff = basis_system(settings.terms, theta, T);
  // Φ and Z are backward differences (causal) of the loop inverses, so their rows are exact
  // where the inverse is (LoopInverse::valid_samples); the fits use those rows only.
  const LoopInverse inverse_y = apply_loop_inverse(feedback, C_ff, y);
  const Eigen::MatrixXd Phi = backward_difference_basis(inverse_y.signal.channel(0), settings.terms, T);
  const Eigen::VectorXd ej = e.channel(0);
  const Eigen::Index p = theta.size();
  const auto fit_rows = [&](Eigen::Index valid) {
    FFTUNE_CHECK_ARG(valid > p, "r", "the task is too short for " + std::to_string(p) + " parameters");
    return valid;
  };

  IvUpdate out;
  Eigen::MatrixXd Z_last;  // IV: the instruments of the last solve, its valid rows
  if (settings.estimator == BasisEstimator::kLeastSquares) {
    const Eigen::Index V = fit_rows(inverse_y.valid_samples);
    out.fit = least_squares(Phi.topRows(V), ej.head(V), names, "reference");
    out.theta_delta = out.fit.coefficients;
    out.bootstrap_iterations = 1;
    out.bootstrap_converged = true;
    out.bootstrap_history.push_back(out.theta_delta);
  } else {
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(theta.size());
    for (int i = 1; i <= settings.bootstrap_iterations; ++i) {
      const Eigen::VectorXd theta_i = theta + delta;
      const StateSpace C_ff_i = basis_system(settings.terms, theta_i, T);
      const LoopInverse inverse_r = apply_loop_inverse(feedback, C_ff_i, r);
      const Eigen::MatrixXd Z = backward_difference_basis(inverse_r.signal.channel(0), settings.terms, T);
      const Eigen::Index V = fit_rows(std::min(inverse_y.valid_samples, inverse_r.valid_samples));
      out.fit = instrumental_variable(Z.topRows(V), Phi.topRows(V), ej.head(V), names, "reference");
      Z_last = Z.topRows(V);
      const double change = (out.fit.coefficients - delta).norm();
      delta = out.fit.coefficients;
      out.bootstrap_history.push_back(delta);
      out.bootstrap_iterations = i;
      if (change <= settings.bootstrap_tolerance * delta.norm()) {
        out.bootstrap_converged = true;
        break;
      }
    }
    out.theta_delta = delta;
    if (out.bootstrap_history.size() >= 2) {
      const Eigen::VectorXd& before = out.bootstrap_history[out.bootstrap_history.size() - 2];
      out.bootstrap_change = delta.norm() > 0 ? (delta - before).norm() / delta.norm() : 0.0;
    }
  }
  out.theta_next = theta + out.theta_delta;
  if (settings.estimator == BasisEstimator::kLeastSquares) {
    out.noise_std = std::numeric_limits<double>::quiet_NaN();
    out.covariance = out.fit.standard_errors.cwiseAbs2().asDiagonal();
    return out;
  }
  // The IV covariance with the coloured residual ε = −H v (header): H x = Ψ θ_{j+1} applied to
  // (C_fb + C_ff^j)^{-1} x, the operator that makes Φ θ_{j+1} from y.
  const Eigen::Index N = y.length(), V = out.fit.residual.size();
  const auto H = [&](Eigen::VectorXd x) {
    const LoopInverse w = apply_loop_inverse(feedback, C_ff, Signal(Eigen::MatrixXd(std::move(x)), T));
    return Eigen::VectorXd(backward_difference_basis(w.signal.channel(0), settings.terms, T) * out.theta_next);
  };
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(N);
  impulse(N / 2) = 1.0;
  const double h2 = H(impulse).squaredNorm() * static_cast<double>(V);
  const Eigen::MatrixXd& Z = Z_last;
  Eigen::MatrixXd Zbar(N, p);
  for (Eigen::Index c = 0; c < p; ++c) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(N);
    z.head(V) = Z.col(c);
    Zbar.col(c) = H(z.reverse()).reverse();
  }
  const Eigen::MatrixXd A_inv = inverse_of_product(Z, Phi.topRows(V));
  const double sigma2 = h2 > 0 ? out.fit.residual.squaredNorm() / h2 : std::numeric_limits<double>::infinity();
  out.noise_std = std::sqrt(sigma2);
  out.covariance = sigma2 * A_inv * (Zbar.transpose() * Zbar) * A_inv.transpose();
  out.fit.standard_errors = out.covariance.diagonal().cwiseSqrt();
  if (out.bootstrap_history.size() >= 2) {
    const Eigen::VectorXd step = out.bootstrap_history.back() - out.bootstrap_history[out.bootstrap_history.size() - 2];
    out.bootstrap_change_se = (step.cwiseAbs().array() / out.fit.standard_errors.array()).maxCoeff();
  }
  if (!out.bootstrap_converged && settings.bootstrap_iterations > 1) {
    out.warning = "the instrument bootstrap stopped at M = " + std::to_string(settings.bootstrap_iterations) +
                  " without converging: the last solve changed θ^Δ by " + format_number(out.bootstrap_change) +
                  " relative (tolerance " + format_number(settings.bootstrap_tolerance) + "), " +
                  format_number(out.bootstrap_change_se) + " standard errors";
  }
  return out;
}

}  // namespace fftune
