#include "core/metrics/metrics.h"

#include <cmath>
#include <limits>
#include <unsupported/Eigen/FFT>

#include "core/common/checks.h"
#include "core/common/error.h"

namespace fftune {

ErrorMetrics error_metrics(const Signal& e) {
  FFTUNE_CHECK_ARG(e.length() > 0, "signal", "is empty");
  ErrorMetrics m;
  const Eigen::Index c = e.channels();
  m.rms.resize(c);
  m.max_abs.resize(c);
  m.two_norm.resize(c);
  for (Eigen::Index i = 0; i < c; ++i) {
    const auto col = e.samples().col(i);
    const double n = static_cast<double>(e.length());
    m.max_abs(i) = col.cwiseAbs().maxCoeff();
    // stableNorm scales as it sums: sqrt(Σ e²) neither underflows to 0 for errors of 1e-300 nor
    // overflows for 1e200 (col.norm() does both). It is +inf only where the true two-norm
    // exceeds the largest double; the RMS, scaled by the peak, is finite for every finite e.
    m.two_norm(i) = col.stableNorm();
    if (std::isfinite(m.two_norm(i))) m.rms(i) = m.two_norm(i) / std::sqrt(n);
    else m.rms(i) = m.max_abs(i) * std::sqrt((col / m.max_abs(i)).squaredNorm() / n);
  }
  return m;
}

namespace {

/// Window [begin, end) around k for a window of W samples, clipped to [0, N).
std::pair<Eigen::Index, Eigen::Index> window_at(Eigen::Index k, int W, Eigen::Index N) {
  const Eigen::Index begin = std::max<Eigen::Index>(0, k - W / 2);
  const Eigen::Index end = std::min<Eigen::Index>(N, k - W / 2 + W);
  return {begin, end};
}

}  // namespace

Signal moving_average(const Signal& e, int window) {
  FFTUNE_CHECK_ARG(window >= 1, "window", "must be >= 1, got " + std::to_string(window));
  const Eigen::Index N = e.length();
  Eigen::MatrixXd out(N, e.channels());
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    const auto col = e.samples().col(c);
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto [b, en] = window_at(k, window, N);
      out(k, c) = col.segment(b, en - b).mean();
    }
  }
  return Signal(std::move(out), e.sample_time_s());
}

Signal moving_std(const Signal& e, int window) {
  FFTUNE_CHECK_ARG(window >= 1, "window", "must be >= 1, got " + std::to_string(window));
  const Eigen::Index N = e.length();
  Eigen::MatrixXd out(N, e.channels());
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    const auto col = e.samples().col(c);
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto [b, en] = window_at(k, window, N);
      const auto seg = col.segment(b, en - b);
      const double mean = seg.mean();
      out(k, c) = std::sqrt((seg.array() - mean).square().mean());
    }
  }
  return Signal(std::move(out), e.sample_time_s());
}

CumulativeSpectrum cumulative_power_spectrum(const Signal& e) {
  const Eigen::Index N = e.length();
  FFTUNE_CHECK_ARG(N >= 2, "signal", "needs at least 2 samples");
  const Eigen::Index half = N / 2;
  CumulativeSpectrum out;
  out.frequencies_hz = Eigen::VectorXd::LinSpaced(half + 1, 0.0, static_cast<double>(half)) /
                       (static_cast<double>(N) * e.sample_time_s());
  out.cumulative.resize(half + 1, e.channels());
  Eigen::FFT<double> fft;
  const double n2 = static_cast<double>(N) * static_cast<double>(N);
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    std::vector<double> x(e.samples().col(c).data(), e.samples().col(c).data() + N);
    std::vector<std::complex<double>> X;
    fft.fwd(X, x);
    double acc = 0.0;
    for (Eigen::Index j = 0; j <= half; ++j) {
      double power = std::norm(X[static_cast<std::size_t>(j)]) / n2;
      const bool self_conjugate = (j == 0) || (N % 2 == 0 && j == half);
      if (!self_conjugate) power *= 2.0;
      acc += power;
      out.cumulative(j, c) = acc;
    }
  }
  return out;
}

Eigen::VectorXd settling_time_s(const Signal& e, double band, Eigen::Index from) {
  require_positive(band, "band");
  FFTUNE_CHECK_ARG(from >= 0 && from < e.length(), "from",
                   "sample " + std::to_string(from) + " is outside the signal of " + std::to_string(e.length()) + " samples");
  Eigen::VectorXd out(e.channels());
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    Eigen::Index last_outside = -1;
    for (Eigen::Index k = from; k < e.length(); ++k) {
      if (std::abs(e.samples()(k, c)) > band) last_outside = k;
    }
    if (last_outside < 0) {
      out(c) = 0.0;
    } else if (last_outside == e.length() - 1) {
      out(c) = std::numeric_limits<double>::infinity();
    } else {
      out(c) = static_cast<double>(last_outside + 1 - from) * e.sample_time_s();
    }
  }
  return out;
}

}  // namespace fftune
