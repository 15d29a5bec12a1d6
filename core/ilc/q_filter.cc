#include "core/ilc/q_filter.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/conversions.h"
#include "core/lti/polynomial.h"
#include "core/signal/filter.h"

namespace fftune {
namespace {

void check_bandwidth(double bandwidth_hz, double T, const char* field) {
  FFTUNE_CHECK_ARG(std::isfinite(bandwidth_hz) && bandwidth_hz > 0.0 && bandwidth_hz <= 0.5 / T, field,
                   "must be in (0, " + format_number(0.5 / T) + "] Hz (the Nyquist frequency), got " + format_number(bandwidth_hz));
}

void check_support(int support) {
  FFTUNE_CHECK_ARG(support >= 1 && support <= 100000, "support", "must be between 1 and 100000 samples, got " + std::to_string(support));
}

}  // namespace

Eigen::VectorXd gaussian_taps(double bandwidth_hz, int support, double T) {
  require_positive(T, "sample_time_s");
  check_bandwidth(bandwidth_hz, T, "bandwidth_hz");
  check_support(support);
  const double S = 1.0 / T;
  const double w = 2.0 * std::numbers::pi * bandwidth_hz;
  const double a = w * w / (S * S * std::log(4.0));
  Eigen::VectorXd taps(2 * support + 1);
  for (int i = -support; i <= support; ++i) taps(i + support) = std::exp(-static_cast<double>(i) * i * a);
  return taps / taps.sum();
}

QFilter QFilter::none() { return QFilter(Eigen::MatrixXd::Ones(1, 1), 0.0, "none"); }

QFilter QFilter::gaussian(double bandwidth_hz, int support, double T) {
  return QFilter(gaussian_taps(bandwidth_hz, support, T), T, "gaussian");
}

QFilter QFilter::from_causal(const TransferFunction& h, int support) {
  FFTUNE_CHECK_ARG(h.time_base().is_discrete(), "filter", "must be discrete-time");
  FFTUNE_CHECK_ARG(h.relative_degree() >= 0, "filter", "must be causal (proper)");
  check_support(support);
  const double T = h.time_base().sample_time_s();
  // Truncated impulse response h(0 … N_Q).
  Eigen::MatrixXd impulse = Eigen::MatrixXd::Zero(support + 1, 1);
  impulse(0, 0) = 1.0;
  const Eigen::VectorXd hk = filter_causal(h, Signal(impulse, T)).samples().col(0);
  // λ_k = Σ_j h(j) h(j + |k|), k = −N_Q … N_Q.
  Eigen::VectorXd taps(2 * support + 1);
  for (int k = 0; k <= support; ++k) {
    double acc = 0.0;
    for (int j = 0; j + k <= support; ++j) acc += hk(j) * hk(j + k);
    taps(support + k) = taps(support - k) = acc;
  }
  FFTUNE_CHECK_ARG(std::abs(taps.sum()) > 1e-300, "filter", "has zero DC gain");
  return QFilter(taps / taps.sum(), T, "causal");
}

QFilter QFilter::butterworth(double bandwidth_hz, int order, int support, double T) {
  require_positive(T, "sample_time_s");
  check_bandwidth(bandwidth_hz, T, "bandwidth_hz");
  FFTUNE_CHECK_ARG(order >= 1 && order <= 10, "order", "must be between 1 and 10");
  // The bilinear Butterworth has |H|² = 1/(1 + (tan(πfT)/tan(πf_cT))^{2n}); Q = |H|² is 1/√2 at
  // Ω when tan(πf_cT) = tan(πΩT) (√2 − 1)^{−1/(2n)}; the analog prototype's ω_c = (2/T) tan(πf_cT).
  FFTUNE_CHECK_ARG(bandwidth_hz < 0.45 / T, "bandwidth_hz", "too close to the Nyquist frequency for a Butterworth Q");
  const double wc = 2.0 / T * std::tan(std::numbers::pi * bandwidth_hz * T) * std::pow(std::sqrt(2.0) - 1.0, -1.0 / (2.0 * order));
  Eigen::VectorXcd poles(order), zeros(order);
  for (int k = 0; k < order; ++k) {
    const std::complex<double> s = wc * std::polar(1.0, std::numbers::pi * (2.0 * k + order + 1) / (2.0 * order));
    poles(k) = (1.0 + s * T / 2.0) / (1.0 - s * T / 2.0);
    zeros(k) = -1.0;
  }
  const Zpk proto(zeros, poles, 1.0, TimeBase::discrete(T));
  const double dc = proto.dc_gain();
  const TransferFunction h = to_transfer_function(Zpk(zeros, poles, 1.0 / dc, TimeBase::discrete(T)));
  QFilter q = from_causal(h, support);
  return q;
}

QFilter QFilter::gaussian_ltv(const Eigen::Ref<const Eigen::VectorXd>& profile, int support, double T) {
  require_positive(T, "sample_time_s");
  check_support(support);
  FFTUNE_CHECK_ARG(profile.size() > 0, "profile", "is empty");
  Eigen::MatrixXd taps(2 * support + 1, profile.size());
  for (Eigen::Index k = 0; k < profile.size(); ++k) {
    FFTUNE_CHECK_ARG(std::isfinite(profile(k)) && profile(k) > 0.0 && profile(k) <= 0.5 / T, "profile",
                     "bandwidth at sample " + std::to_string(k) + " is " + format_number(profile(k)) + " Hz; it must be in (0, " +
                         format_number(0.5 / T) + "]");
    taps.col(k) = gaussian_taps(profile(k), support, T);
  }
  return QFilter(std::move(taps), T, "gaussian_ltv");
}

Eigen::VectorXd QFilter::taps(Eigen::Index k) const { return is_time_varying() ? taps_.col(k) : taps_.col(0); }

Signal QFilter::apply(const Signal& u) const {
  if (kind_ == "none") return u;
  FFTUNE_CHECK_ARG(std::abs(u.sample_time_s() - sample_time_s_) <= 1e-12 * sample_time_s_, "signal",
                   "sample time " + format_number(u.sample_time_s()) + " s differs from the Q-filter's " +
                       format_number(sample_time_s_) + " s");
  if (!is_time_varying()) return filter_fir_centered(taps_.col(0), u, FirEdge::kRenormalize);
  FFTUNE_CHECK_ARG(u.length() == taps_.cols(), "signal",
                   "has " + std::to_string(u.length()) + " samples but the bandwidth profile " + std::to_string(taps_.cols()));
  const Eigen::Index N = u.length();
  const Eigen::Index M = support();
  Eigen::MatrixXd y(N, u.channels());
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    const double* in = u.samples().col(c).data();
    for (Eigen::Index k = 0; k < N; ++k) {
      const double* lambda = taps_.col(k).data();  // λ_i at index i + M
      const Eigen::Index i_min = std::max(-M, k - (N - 1)), i_max = std::min(M, k);
      double acc = 0.0, used = 0.0;
      for (Eigen::Index i = i_min; i <= i_max; ++i) {
        acc += lambda[i + M] * in[k - i];
        used += lambda[i + M];
      }
      y(k, c) = used != 0.0 ? acc / used : 0.0;  // taps sum to 1: renormalize by the used part
    }
  }
  return Signal(std::move(y), u.sample_time_s());
}

Eigen::VectorXd QFilter::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& f, Eigen::Index k) const {
  Eigen::VectorXd out(f.size());
  if (kind_ == "none") return Eigen::VectorXd::Ones(f.size());
  const Eigen::VectorXd t = taps(k);
  const int M = support();
  for (Eigen::Index j = 0; j < f.size(); ++j) {
    const double w = 2.0 * std::numbers::pi * f(j) * sample_time_s_;
    double acc = t(M);
    for (int i = 1; i <= M; ++i) acc += 2.0 * t(M + i) * std::cos(w * i);  // symmetric taps
    out(j) = acc;
  }
  return out;
}

double QFilter::half_power_hz(Eigen::Index k) const {
  if (kind_ == "none") return std::numeric_limits<double>::infinity();
  const double target = 1.0 / std::sqrt(2.0);
  auto q = [&](double f) { return frequency_response(Eigen::VectorXd::Constant(1, f), k)(0); };
  const double nyquist = 0.5 / sample_time_s_;
  // First crossing on a grid, then bisection.
  const int n = 4000;
  double lo = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double f = nyquist * i / n;
    if (q(f) <= target) {
      double a = lo, b = f;
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (a + b);
        (q(m) > target ? a : b) = m;
      }
      return 0.5 * (a + b);
    }
    lo = f;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace fftune
