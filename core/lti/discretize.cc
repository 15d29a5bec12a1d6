#include "core/lti/discretize.h"

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"

namespace fftune {

TransferFunction pade(double delay_s, int order) {
  FFTUNE_CHECK_ARG(std::isfinite(delay_s) && delay_s >= 0.0, "delay_s",
                   "must be finite and >= 0, got " + format_number(delay_s));
  FFTUNE_CHECK_ARG(order >= 1 && order <= 10, "pade_order", "must be between 1 and 10, got " + std::to_string(order));
  if (delay_s == 0.0) return TransferFunction::continuous(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1));
  // c_k computed by the recurrence c_{k+1} = c_k (p − k) / ((2p − k)(k + 1)), c_0 = 1.
  Eigen::VectorXd num(order + 1), den(order + 1);
  double c = 1.0;
  for (int k = 0; k <= order; ++k) {
    const double tk = std::pow(delay_s, k);
    // Descending powers: coefficient of s^k sits at index order − k.
    num(order - k) = c * tk * ((k % 2 == 0) ? 1.0 : -1.0);
    den(order - k) = c * tk;
    c *= static_cast<double>(order - k) / (static_cast<double>(2 * order - k) * static_cast<double>(k + 1));
  }
  return TransferFunction::continuous(num, den);
}

StateSpace discretize_zoh(const StateSpace& continuous, double sample_time_s) {
  FFTUNE_CHECK_ARG(continuous.time_base().is_continuous(), "system", "ZOH discretization needs a continuous-time system");
  require_positive(sample_time_s, "sample_time_s");
  const int n = continuous.states();
  const int m = continuous.inputs();
  if (n == 0) return StateSpace::gain(continuous.D(), TimeBase::discrete(sample_time_s));
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = continuous.A() * sample_time_s;
  augmented.topRightCorner(n, m) = continuous.B() * sample_time_s;
  const Eigen::MatrixXd E = augmented.exp();
  require_finite(E, "system");
  return StateSpace::discrete(E.topLeftCorner(n, n), E.topRightCorner(n, m), continuous.C(), continuous.D(), sample_time_s);
}

StateSpace discretize_zoh(const TransferFunction& continuous, double sample_time_s, int pade_order) {
  FFTUNE_CHECK_ARG(continuous.time_base().is_continuous(), "system", "ZOH discretization needs a continuous-time model");
  const TransferFunction rational(continuous.num(), continuous.den(), TimeBase::continuous());
  StateSpace model = to_state_space(rational);
  if (continuous.input_delay_s() > 0.0) model = series(to_state_space(pade(continuous.input_delay_s(), pade_order)), model);
  return discretize_zoh(model, sample_time_s);
}

StateSpace discretize_zoh(const Zpk& continuous, double sample_time_s) {
  FFTUNE_CHECK_ARG(continuous.time_base().is_continuous(), "system", "ZOH discretization needs a continuous-time model");
  return discretize_zoh(to_state_space(continuous), sample_time_s);
}

StateSpace discretize_tustin(const StateSpace& continuous, double sample_time_s, double prewarp_hz) {
  FFTUNE_CHECK_ARG(continuous.time_base().is_continuous(), "system", "Tustin discretization needs a continuous-time system");
  require_positive(sample_time_s, "sample_time_s");
  const double nyquist_hz = 0.5 / sample_time_s;
  FFTUNE_CHECK_ARG(std::isfinite(prewarp_hz) && prewarp_hz >= 0.0 && prewarp_hz < nyquist_hz, "prewarp_hz",
                   "must be >= 0 and below the Nyquist frequency " + format_number(nyquist_hz) + " Hz, got " + format_number(prewarp_hz));
  const double alpha = prewarp_hz > 0.0 ? 2.0 * std::numbers::pi * prewarp_hz / std::tan(std::numbers::pi * prewarp_hz * sample_time_s)
                                        : 2.0 / sample_time_s;
  const int n = continuous.states();
  if (n == 0) return StateSpace::gain(continuous.D(), TimeBase::discrete(sample_time_s));
  Eigen::MatrixXd shifted = -continuous.A();
  shifted.diagonal().array() += alpha;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(shifted);
  FFTUNE_CHECK_ARG(lu.rcond() > 1e-14, "system",
                   "has a pole at s = 2/T (or at the prewarped α = " + format_number(alpha) + " rad/s), which Tustin maps to z = ∞");
  Eigen::MatrixXd plus = continuous.A();
  plus.diagonal().array() += alpha;
  const double root = std::sqrt(2.0 * alpha);
  const Eigen::MatrixXd MB = lu.solve(continuous.B());
  const Eigen::MatrixXd CM = continuous.C() * lu.inverse();
  return StateSpace::discrete(lu.solve(plus), root * MB, root * CM, continuous.D() + continuous.C() * MB, sample_time_s);
}

StateSpace discretize_matched(const StateSpace& continuous, double sample_time_s) {
  FFTUNE_CHECK_ARG(continuous.time_base().is_continuous(), "system", "matched discretization needs a continuous-time system");
  FFTUNE_CHECK_ARG(continuous.is_siso(), "system", "matched discretization is SISO (give a MIMO controller in z, or use zoh or tustin)");
  require_positive(sample_time_s, "sample_time_s");
  const double T = sample_time_s;
  const Zpk g = to_zpk(continuous);
  const Eigen::Index np = g.poles().size(), nz = g.zeros().size();
  FFTUNE_CHECK_ARG(nz <= np, "system", "is improper (" + std::to_string(nz) + " zeros, " + std::to_string(np) + " poles)");
  const Eigen::Index at_minus_one = np > nz ? np - nz - 1 : 0;
  Eigen::VectorXcd zeros(nz + at_minus_one), poles(np);
  for (Eigen::Index i = 0; i < nz; ++i) zeros(i) = std::exp(g.zeros()(i) * T);
  zeros.tail(at_minus_one).setConstant(-1.0);
  for (Eigen::Index i = 0; i < np; ++i) poles(i) = std::exp(g.poles()(i) * T);
  if (g.gain() == 0.0) return StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), TimeBase::discrete(T));
  const Zpk unit(zeros, poles, 1.0, TimeBase::discrete(T));
  // Where to match the gain: s = 0 unless a root sits at the origin.
  const double origin = 1e-9 / T;
  bool root_at_origin = false;
  for (const auto& r : {g.zeros(), g.poles()})
    for (Eigen::Index i = 0; i < r.size(); ++i) root_at_origin = root_at_origin || std::abs(r(i)) < origin;
  const double w0 = root_at_origin ? 1e-3 * std::numbers::pi / T : 0.0;
  const std::complex<double> gc = g.evaluate(std::complex<double>(0.0, w0));
  const std::complex<double> gd = unit.evaluate(std::polar(1.0, w0 * T));
  FFTUNE_CHECK_ARG(std::isfinite(std::abs(gc)) && std::abs(gd) > 0.0 && std::isfinite(std::abs(gd)), "system",
                   "has no finite, nonzero gain at the matching frequency " + format_number(w0 / (2.0 * std::numbers::pi)) + " Hz");
  const double k = (std::real(gc / gd) >= 0.0 ? 1.0 : -1.0) * std::abs(gc) / std::abs(gd);
  return to_state_space(Zpk(zeros, poles, k, TimeBase::discrete(T)));
}

}  // namespace fftune
