#include "core/metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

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
