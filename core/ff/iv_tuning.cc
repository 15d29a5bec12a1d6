#include "core/ff/iv_tuning.h"

#include <algorithm>

#include "core/common/checks.h"
#include "core/ff/loop_inverse.h"

namespace fftune {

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
  }
  out.theta_next = theta + out.theta_delta;
  return out;
}

}  // namespace fftune
