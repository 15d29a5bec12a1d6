#include "core/ilc/convergence.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <unsupported/Eigen/FFT>

#include "core/common/error.h"
#include "core/lti/frequency_evaluator.h"
#include "core/lti/interconnect.h"
#include "core/lti/loop_analysis.h"

namespace fftune {

StateSpace feedforward_process(const StateSpace& plant, const StateSpace& feedback, FeedforwardStructure structure) {
  const LoopSystems loops = loop_systems(plant, feedback);
  return structure == FeedforwardStructure::kParallel ? loops.process_sensitivity : loops.complementary;
}

ConvergenceAnalysis analyze_convergence(const Eigen::Ref<const Eigen::VectorXd>& f, const std::vector<Eigen::MatrixXcd>& P,
                                        const std::vector<Eigen::MatrixXcd>& L, const QFilter& q) {
  FFTUNE_CHECK_ARG(static_cast<Eigen::Index>(P.size()) == f.size(), "P", "needs one response per frequency");
  FFTUNE_CHECK_ARG(static_cast<Eigen::Index>(L.size()) == f.size(), "L", "needs one response per frequency");
  ConvergenceAnalysis a;
  a.frequencies_hz = f;
  a.sigma.resize(f.size());
  a.q = q.frequency_response(f).cwiseAbs();
  a.first_failure_hz = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const auto& Pi = P[static_cast<std::size_t>(i)];
    const auto& Li = L[static_cast<std::size_t>(i)];
    FFTUNE_CHECK_ARG(Li.cols() == Pi.rows() && Li.rows() == Pi.cols(), "L", "dimensions do not fit P");
    const Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(Li.rows(), Pi.cols()) - Li * Pi;
    a.sigma(i) = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()(0);
    if (a.sigma(i) >= 1.0 && !std::isfinite(a.first_failure_hz)) a.first_failure_hz = f(i);
  }
  a.product = a.q.cwiseProduct(a.sigma);
  Eigen::Index imax = 0;
  a.max_product = f.size() > 0 ? a.product.maxCoeff(&imax) : 0.0;
  a.max_product_hz = f.size() > 0 ? f(imax) : 0.0;
  a.converges = a.max_product < 1.0;
  return a;
}

ConvergenceAnalysis analyze_model_inversion(const AxisModel& axis, double gamma, const QFilter& q, int points) {
  const StateSpace nominal = feedforward_process(axis.plant, axis.feedback, axis.structure);
  const StateSpace truth = feedforward_process(axis.simulator.plant, axis.feedback, axis.structure);
  const double nyquist = axis.plant.time_base().nyquist_hz();
  const Eigen::VectorXd f = log_frequency_grid(nyquist * 1e-4, 0.999 * nyquist, points);
  const auto Pn = nominal.frequency_response(f);
  std::vector<Eigen::MatrixXcd> L;
  L.reserve(Pn.size());
  for (const auto& p : Pn) L.push_back(gamma * p.inverse());
  return analyze_convergence(f, truth.frequency_response(f), L, q);
}

Signal predicted_asymptotic_error(const AxisModel& axis, double gamma, const QFilter& q, const Signal& r) {
  FFTUNE_CHECK_ARG(!q.is_time_varying(), "q", "eq. 7 needs an LTI Q-filter");
  const StateSpace nominal = feedforward_process(axis.plant, axis.feedback, axis.structure);
  const StateSpace truth = feedforward_process(axis.simulator.plant, axis.feedback, axis.structure);
  const StateSpace S = loop_systems(axis.simulator.plant, axis.feedback).sensitivity;
  const Eigen::Index N = r.length();
  const int p = axis.plant.outputs();
  FFTUNE_CHECK_ARG(r.channels() <= p, "reference", "has more channels than the axis has outputs");
  const Eigen::Index M = 2 * N;  // zero padding against wrap-around
  const double T = r.sample_time_s();
  Eigen::FFT<double> fft;
  std::vector<std::vector<std::complex<double>>> R(static_cast<std::size_t>(p));
  for (int c = 0; c < p; ++c) {
    std::vector<double> x(static_cast<std::size_t>(M), 0.0);
    if (c < r.channels()) {
      for (Eigen::Index k = 0; k < N; ++k) x[static_cast<std::size_t>(k)] = r.samples()(k, c);
    }
    fft.fwd(R[static_cast<std::size_t>(c)], x);
  }
  std::vector<std::vector<std::complex<double>>> E(static_cast<std::size_t>(p), std::vector<std::complex<double>>(static_cast<std::size_t>(M)));
  const FrequencyEvaluator truth_at(truth), nominal_at(nominal), S_at(S);  // N + 1 points each
  for (Eigen::Index b = 0; b <= M / 2; ++b) {
    const double f = static_cast<double>(b) / (static_cast<double>(M) * T);
    const std::complex<double> z = axis.plant.time_base().frequency_point(f);
    const Eigen::MatrixXcd Pt = truth_at(z), Pn = nominal_at(z), Sz = S_at(z);
    const Eigen::MatrixXcd Lz = gamma * Pn.inverse();
    const double qz = q.frequency_response(Eigen::VectorXd::Constant(1, f))(0);
    const Eigen::Index m = Lz.rows();
    const Eigen::MatrixXcd inner = Eigen::MatrixXcd::Identity(m, m) - qz * (Eigen::MatrixXcd::Identity(m, m) - Lz * Pt);
    const Eigen::MatrixXcd H = (Eigen::MatrixXcd::Identity(p, p) - Pt * inner.inverse() * (qz * Lz)) * Sz;
    Eigen::VectorXcd rb(p);
    for (int c = 0; c < p; ++c) rb(c) = R[static_cast<std::size_t>(c)][static_cast<std::size_t>(b)];
    const Eigen::VectorXcd eb = H * rb;
    for (int c = 0; c < p; ++c) {
      E[static_cast<std::size_t>(c)][static_cast<std::size_t>(b)] = eb(c);
      if (b > 0 && b < M - b) E[static_cast<std::size_t>(c)][static_cast<std::size_t>(M - b)] = std::conj(eb(c));
    }
  }
  Eigen::MatrixXd out(N, p);
  for (int c = 0; c < p; ++c) {
    std::vector<double> x;
    fft.inv(x, E[static_cast<std::size_t>(c)]);
    for (Eigen::Index k = 0; k < N; ++k) out(k, c) = x[static_cast<std::size_t>(k)];
  }
  return Signal(std::move(out), T);
}

}  // namespace fftune
