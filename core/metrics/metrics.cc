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

/// Mean and variance of a sliding window, O(1) per step. The window's samples enter as
/// deviations d = x − c from a centre c near their mean, whose sums S1 = Σ d and S2 = Σ d² are
/// updated as samples enter and leave: mean = c + S1/n, variance = S2/n − (S1/n)².
///
/// Why not running sums of x and x² (the textbook O(1) update): on nanometre noise over a metre
/// offset, Σ x² is about n·1 m² and its rounding (1e-16 of it per step) is larger than the n·1e-18 m²
/// of spread it is meant to hold, so the variance comes out as noise or negative. With the centre
/// near the mean, S2 is of the size of the spread itself. Rounding errors still accumulate as
/// samples come and go (a step or spike leaves its rounding behind in S1 and S2 after it has left
/// the window): every update adds its rounding bound (2⁻⁵³ of the new partial sum) to a running
/// bound, and when the bound exceeds 2⁻³² of the mean's or the variance's own size, the window is
/// summed afresh around its present mean. Smooth data never triggers that; each step or spike does
/// once or twice, at O(W) each.
class SlidingMoments {
 public:
  explicit SlidingMoments(const double* x) : x_(x) {}

  /// Moves to the window [begin, end); windows only move forward.
  void move_to(Eigen::Index begin, Eigen::Index end) {
    if (end_ == 0 || begin >= end_) {
      recentre(begin, end);
      return;
    }
    for (; end_ < end; ++end_) add(x_[end_], 1.0);
    for (; begin_ < begin; ++begin_) add(x_[begin_], -1.0);
    if (!accurate()) recentre(begin, end);
  }
  double mean() const { return centre_ + s1_ / n(); }
  double variance() const { return std::max(0.0, s2_ / n() - (s1_ / n()) * (s1_ / n())); }

 private:
  static constexpr double kUnitRoundoff = 0x1p-53;
  static constexpr double kTolerance = 0x1p-32;

  double n() const { return static_cast<double>(end_ - begin_); }

  void add(double x, double sign) {
    const double d = x - centre_;  // the same value when x leaves as when it came in
    s1_ += sign * d;
    s2_ += sign * (d * d);
    bound1_ += std::abs(s1_);
    bound2_ += std::abs(s2_);
  }
  /// Whether the rounding bounds are within kTolerance of the mean's or the spread's size (for
  /// the mean) and of the variance (for the variance); in sums over n, without divisions:
  /// B = n² var = n S2 − S1², u·bound1 ≤ tol·|n c + S1| or (u·bound1)² ≤ tol²·B, and
  /// u·(n bound2 + 2 |S1| bound1 + 3 n S2) ≤ tol·B.
  bool accurate() const {
    const double n = this->n();
    const double spread = n * s2_ - s1_ * s1_;
    const double mean_error = kUnitRoundoff * bound1_;
    const bool mean_ok = mean_error <= kTolerance * std::abs(n * centre_ + s1_) || mean_error * mean_error <= kTolerance * kTolerance * spread;
    const double var_error = kUnitRoundoff * (n * bound2_ + 2.0 * std::abs(s1_) * bound1_ + 3.0 * n * std::abs(s2_));
    return mean_ok && var_error <= kTolerance * spread;
  }
  void recentre(Eigen::Index begin, Eigen::Index end) {
    begin_ = begin;
    end_ = end;
    double sum = 0.0;
    for (Eigen::Index i = begin; i < end; ++i) sum += x_[i];
    centre_ = sum / n();
    s1_ = s2_ = bound1_ = bound2_ = 0.0;
    for (Eigen::Index i = begin; i < end; ++i) add(x_[i], 1.0);
  }

  const double* x_;
  Eigen::Index begin_ = 0, end_ = 0;
  double centre_ = 0.0;
  double s1_ = 0.0, s2_ = 0.0;          // Σ d, Σ d² over the window
  double bound1_ = 0.0, bound2_ = 0.0;  // Σ of |partial sums| since the last recentre
};

/// MA (want_std false) or MSD of every channel through SlidingMoments.
Signal sliding(const Signal& e, int window, bool want_std) {
  FFTUNE_CHECK_ARG(window >= 1, "window", "must be >= 1, got " + std::to_string(window));
  const Eigen::Index N = e.length();
  Eigen::MatrixXd out(N, e.channels());
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    SlidingMoments m(e.samples().col(c).data());
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto [b, en] = window_at(k, window, N);
      m.move_to(b, en);
      out(k, c) = want_std ? std::sqrt(m.variance()) : m.mean();
    }
  }
  return Signal(std::move(out), e.sample_time_s());
}

}  // namespace

Signal moving_average(const Signal& e, int window) { return sliding(e, window, false); }

Signal moving_std(const Signal& e, int window) { return sliding(e, window, true); }

Signal moving_average_direct(const Signal& e, int window) {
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

Signal moving_std_two_pass(const Signal& e, int window) {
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
