#include "core/metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/stage/virtual_stage.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1e-3;

Signal sine(Eigen::Index N, double amplitude, double f_hz, double offset = 0.0) {
  Eigen::MatrixXd x(N, 1);
  for (Eigen::Index k = 0; k < N; ++k) x(k, 0) = offset + amplitude * std::sin(2 * std::numbers::pi * f_hz * k * kT);
  return Signal(x, kT);
}

TEST(ErrorMetrics, SineOverWholePeriods) {
  const ErrorMetrics m = error_metrics(sine(1000, 3.0, 10.0));  // 10 whole periods
  EXPECT_NEAR(m.rms(0), 3.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.max_abs(0), 3.0, 1e-12);
  EXPECT_NEAR(m.two_norm(0), 3.0 / std::sqrt(2.0) * std::sqrt(1000.0), 1e-9);
}

// Errors at the ends of the double range: sqrt(Σ e²) of e = 1e-300 underflows to 0 and of
// e = 1e200 overflows to inf when summed plainly; the metrics are the closed forms
// rms = |a|, two_norm = |a|·sqrt(N) for a constant a.
TEST(ErrorMetrics, TinyAndHugeErrorsGiveTheirTrueValues) {
  for (const double a : {1e-300, 4.9e-324, 1e200, -1e300}) {
    const Eigen::Index N = 400;
    const ErrorMetrics m = error_metrics(Signal(Eigen::MatrixXd::Constant(N, 1, a), kT));
    EXPECT_NEAR(m.rms(0), std::abs(a), 1e-14 * std::abs(a)) << a;
    EXPECT_EQ(m.max_abs(0), std::abs(a)) << a;
    EXPECT_NEAR(m.two_norm(0), std::abs(a) * 20.0, 1e-14 * std::abs(a) * 20.0) << a;
  }
  // Near the largest double the two-norm itself is not representable; the RMS still is.
  const double big = 0.9 * std::numeric_limits<double>::max();
  const ErrorMetrics m = error_metrics(Signal(Eigen::MatrixXd::Constant(100, 1, big), kT));
  EXPECT_TRUE(std::isinf(m.two_norm(0)));
  EXPECT_NEAR(m.rms(0), big, 1e-14 * big);
}

TEST(MovingAverageAndStd, EqualBruteForceWindowsIncludingEnds) {
  const Signal e(1e-9 * seeded_normal(300, 2, 4).array() + 0.5, kT);  // nm noise on a large offset
  const int W = 21;
  const Signal ma = moving_average(e, W), msd = moving_std(e, W);
  for (Eigen::Index k : {0, 5, 10, 150, 289, 299}) {
    for (Eigen::Index c = 0; c < 2; ++c) {
      const Eigen::Index b = std::max<Eigen::Index>(0, k - W / 2), en = std::min<Eigen::Index>(300, k - W / 2 + W);
      double sum = 0;
      for (Eigen::Index i = b; i < en; ++i) sum += e.samples()(i, c);
      const double mean = sum / static_cast<double>(en - b);
      double ss = 0;
      for (Eigen::Index i = b; i < en; ++i) ss += (e.samples()(i, c) - mean) * (e.samples()(i, c) - mean);
      EXPECT_NEAR(ma.samples()(k, c), mean, 1e-15);
      EXPECT_NEAR(msd.samples()(k, c), std::sqrt(ss / static_cast<double>(en - b)), 1e-6 * 1e-9);
    }
  }
  EXPECT_TRUE(testing::throws_invalid([&] { moving_average(e, 0); }, "window"));
}

/// The largest deviation of the sliding forms from their oracles, each relative to the stated
/// tolerance: MA to 1e-13 of |MA| + MSD, MSD to 1e-9 of MSD plus 1e-15 of |MA| (the two-pass
/// form's own rounding of the mean, 2⁻⁵³ of |MA| a few times over). ≤ 1 passes.
double worst_vs_oracle(const Signal& ma, const Signal& msd, const Signal& e, int W) {
  const Signal ma_o = moving_average_direct(e, W), msd_o = moving_std_two_pass(e, W);
  double worst = 0.0;
  for (Eigen::Index c = 0; c < e.channels(); ++c) {
    for (Eigen::Index k = 0; k < e.length(); ++k) {
      const double m = ma_o.samples()(k, c), s = msd_o.samples()(k, c);
      worst = std::max(worst, std::abs(ma.samples()(k, c) - m) / (1e-13 * (std::abs(m) + s) + 1e-300));
      worst = std::max(worst, std::abs(msd.samples()(k, c) - s) / (1e-9 * s + 1e-15 * std::abs(m) + 1e-300));
    }
  }
  return worst;
}

/// The textbook O(1) update the sliding forms must not be: running sums of e and e², the
/// variance as Σe²/n − (Σe/n)².
std::pair<Signal, Signal> running_sums_of_squares(const Signal& e, int W) {
  const Eigen::Index N = e.length();
  Eigen::MatrixXd ma(N, 1), msd(N, 1);
  const auto x = e.samples().col(0);
  double s1 = 0.0, s2 = 0.0;
  Eigen::Index b = 0, en = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Index nb = std::max<Eigen::Index>(0, k - W / 2), ne = std::min<Eigen::Index>(N, k - W / 2 + W);
    for (; en < ne; ++en) s1 += x(en), s2 += x(en) * x(en);
    for (; b < nb; ++b) s1 -= x(b), s2 -= x(b) * x(b);
    const double n = static_cast<double>(en - b);
    ma(k, 0) = s1 / n;
    msd(k, 0) = std::sqrt(std::max(0.0, s2 / n - (s1 / n) * (s1 / n)));
  }
  return {Signal(ma, e.sample_time_s()), Signal(msd, e.sample_time_s())};
}

TEST(MovingAverageAndStd, SlidingFormsEqualTheDirectOraclesOnRandomSignals) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index N = 1 + static_cast<Eigen::Index>(rng() % 3000);
    Eigen::MatrixXd x = seeded_normal(N, 2, rng());
    switch (trial % 6) {
      case 0: break;
      case 1: x = (x.array() * 1e-9 + 0.5).matrix(); break;                  // nm noise on a large offset
      case 2: x.bottomRows(N / 2).array() += 1e3; break;                       // a step
      case 3: x.array() *= 1e-12; x(N / 2, 0) = 1e6; break;                    // a spike that then leaves
      case 4: for (Eigen::Index k = 0; k < N; ++k) x.row(k).array() = 1e6 + 1e-3 * static_cast<double>(k) + 1e-6 * x.row(k).array(); break;
      default: x.topRows(N / 3).setZero(); x(N - 1, 1) = -4.0; break;         // exact zeros, then noise
    }
    const Signal e(x, kT);
    for (const int W : {1, 2, 3, 21, 210, 5000}) {
      EXPECT_LE(worst_vs_oracle(moving_average(e, W), moving_std(e, W), e, W), 1.0) << "trial " << trial << " N " << N << " W " << W;
    }
  }
}

TEST(MovingAverageAndStd, SlidingStdKeepsMicrometreNoiseOnAMegaOffsetWhereRunningSumsOfSquaresLoseIt) {
  // 1e6 + 1e-6·noise (a micrometre on a thousand kilometres, or the ratio of nanometre errors to
  // a millimetre-scaled position in µm): Σ e² over 210 samples is 2e14 and its rounding alone is
  // 0.03 per update, 1e10 times the spread the window holds.
  const Eigen::Index N = 20000;
  const int W = 210;
  const Signal e((1e6 + 1e-6 * seeded_normal(N, 1, 5).array()).matrix(), kT);
  EXPECT_LE(worst_vs_oracle(moving_average(e, W), moving_std(e, W), e, W), 1.0);
  // The same check fails the textbook update by many orders of magnitude: it can tell.
  const auto [naive_ma, naive_msd] = running_sums_of_squares(e, W);
  EXPECT_GT(worst_vs_oracle(naive_ma, naive_msd, e, W), 1e3);
}

TEST(CumulativePowerSpectrum, EndsAtTheMeanSquareAndStepsAtTheSineFrequency) {
  const Signal e = sine(2000, 2.0, 50.0, 0.5);
  const CumulativeSpectrum c = cumulative_power_spectrum(e);
  const double mean_square = e.samples().squaredNorm() / 2000.0;
  EXPECT_NEAR(c.cumulative(c.cumulative.rows() - 1, 0), mean_square, 1e-12);
  EXPECT_NEAR(c.frequencies_hz(c.frequencies_hz.size() - 1), 500.0, 1e-12);  // Nyquist
  // DC power 0.25 below 50 Hz, plus the sine's A²/2 = 2 from 50 Hz on.
  const Eigen::Index k50 = 100;  // f = k/(N T) = k/2
  EXPECT_NEAR(c.cumulative(k50 - 1, 0), 0.25, 1e-12);
  EXPECT_NEAR(c.cumulative(k50, 0), 2.25, 1e-12);
}

TEST(SettlingTime, TimeUntilTheErrorStaysInTheBand) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(100, 2);
  x.col(0).segment(10, 20).setConstant(1.0);  // leaves the band until sample 29
  x(99, 1) = 1.0;                              // still outside at the end
  const Eigen::VectorXd t = settling_time_s(Signal(x, kT), 0.5, 5);
  EXPECT_NEAR(t(0), (30 - 5) * kT, 1e-15);
  EXPECT_TRUE(std::isinf(t(1)));
  EXPECT_TRUE(testing::throws_invalid([&] { settling_time_s(Signal(x, kT), 0.0, 0); }, "band"));
}

}  // namespace
}  // namespace fftune
