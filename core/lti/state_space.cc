#include "core/lti/state_space.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <Eigen/LU>
#include <limits>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/frequency_evaluator.h"
#include "core/lti/stability.h"

namespace fftune {

StateSpace::StateSpace(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D, TimeBase time_base)
    : A_(std::move(A)), B_(std::move(B)), C_(std::move(C)), D_(std::move(D)), time_base_(time_base) {
  FFTUNE_CHECK_ARG(A_.rows() == A_.cols(), "A", "must be square, got " + format_shape(A_.rows(), A_.cols()));
  const Eigen::Index n = A_.rows();
  // An empty B or C of a static gain may arrive as 0x0; give it the right shape.
  if (n == 0) {
    B_.resize(0, D_.cols());
    C_.resize(D_.rows(), 0);
  }
  FFTUNE_CHECK_ARG(B_.rows() == n, "B",
                   "must have " + std::to_string(n) + " rows (states), got " + format_shape(B_.rows(), B_.cols()));
  FFTUNE_CHECK_ARG(C_.cols() == n, "C",
                   "must have " + std::to_string(n) + " columns (states), got " + format_shape(C_.rows(), C_.cols()));
  FFTUNE_CHECK_ARG(D_.rows() == C_.rows() && D_.cols() == B_.cols(), "D",
                   "must be " + format_shape(C_.rows(), B_.cols()) + " (outputs x inputs), got " +
                       format_shape(D_.rows(), D_.cols()));
  FFTUNE_CHECK_ARG(B_.cols() > 0 && C_.rows() > 0, "D", "a system needs at least one input and one output");
  require_finite(A_, "A");
  require_finite(B_, "B");
  require_finite(C_, "C");
  require_finite(D_, "D");
}

StateSpace StateSpace::gain(Eigen::MatrixXd D, TimeBase time_base) {
  const Eigen::Index p = D.rows();
  const Eigen::Index m = D.cols();
  return StateSpace(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, m), Eigen::MatrixXd(p, 0), std::move(D), time_base);
}

Eigen::MatrixXcd StateSpace::evaluate(std::complex<double> x) const {
  Eigen::MatrixXcd G = D_.cast<std::complex<double>>();
  if (states() == 0) return G;
  Eigen::MatrixXcd M = -A_.cast<std::complex<double>>();
  M.diagonal().array() += x;
  G += C_.cast<std::complex<double>>() * M.partialPivLu().solve(B_.cast<std::complex<double>>());
  return G;
}

std::vector<Eigen::MatrixXcd> StateSpace::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  require_finite(frequencies_hz, "frequencies_hz");
  std::vector<Eigen::MatrixXcd> out;
  out.reserve(static_cast<std::size_t>(frequencies_hz.size()));
  if (frequencies_hz.size() == 1) {
    out.push_back(evaluate(time_base_.frequency_point(frequencies_hz(0))));
    return out;
  }
  const FrequencyEvaluator g(*this);  // one Hessenberg reduction, O(n²) per frequency
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i) out.push_back(g.at_frequency(frequencies_hz(i)));
  return out;
}

Eigen::VectorXcd StateSpace::frequency_response_siso(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  FFTUNE_CHECK_ARG(is_siso(), "system",
                   "expected a SISO system, got " + std::to_string(outputs()) + " outputs x " + std::to_string(inputs()) + " inputs");
  const auto responses = frequency_response(frequencies_hz);
  Eigen::VectorXcd out(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i) out(i) = responses[static_cast<std::size_t>(i)](0, 0);
  return out;
}

Eigen::VectorXcd StateSpace::poles() const {
  if (states() == 0) return Eigen::VectorXcd(0);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(A_, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) throw NumericalFailure("eigenvalues of A did not converge");
  return solver.eigenvalues();
}

bool StateSpace::is_stable() const { return roots_are_stable(poles(), time_base_); }

Eigen::MatrixXd StateSpace::dc_gain() const {
  if (states() == 0) return D_;
  Eigen::MatrixXd M = -A_;
  if (time_base_.is_discrete()) M.diagonal().array() += 1.0;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  lu.setThreshold(1e-13);
  if (!lu.isInvertible() || std::abs(lu.determinant()) < 1e-300 * scale) {
    return Eigen::MatrixXd::Constant(outputs(), inputs(), std::numeric_limits<double>::infinity());
  }
  return C_ * lu.solve(B_) + D_;
}

Eigen::MatrixXd StateSpace::markov_parameter(int k) const {
  FFTUNE_CHECK_ARG(k >= 0, "k", "must be >= 0");
  if (k == 0) return D_;
  Eigen::MatrixXd AkB = B_;
  for (int i = 1; i < k; ++i) AkB = A_ * AkB;
  return C_ * AkB;
}

Eigen::VectorXi StateSpace::relative_degrees(double tol) const {
  Eigen::VectorXi degrees = Eigen::VectorXi::Constant(outputs(), -1);
  // "Non-zero" is judged relative to the size of the factors of each Markov parameter, so that a
  // row of C A^{k-1} B that is a rounding residue of cancelling terms counts as zero.
  const double feedthrough_scale = std::max(D_.norm(), states() > 0 ? C_.norm() * B_.norm() : 0.0);
  for (int i = 0; i < outputs(); ++i) {
    if (D_.row(i).cwiseAbs().maxCoeff() > tol * feedthrough_scale) degrees(i) = 0;
  }
  Eigen::MatrixXd AkB = B_;  // A^{k-1} B
  for (int k = 1; k <= states() + 1 && states() > 0; ++k) {
    const Eigen::MatrixXd M = C_ * AkB;
    for (int i = 0; i < outputs(); ++i) {
      const double scale = C_.row(i).norm() * AkB.norm();
      if (degrees(i) < 0 && scale > 0.0 && M.row(i).cwiseAbs().maxCoeff() > tol * scale) degrees(i) = k;
    }
    AkB = A_ * AkB;
  }
  return degrees;
}

int StateSpace::relative_degree(double tol) const {
  FFTUNE_CHECK_ARG(is_siso(), "system", "relative_degree() needs a SISO system; use relative_degrees()");
  return relative_degrees(tol)(0);
}

}  // namespace fftune
