#include "core/ilc/wigner_ville.h"

#include <gtest/gtest.h>

#include <numbers>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1.0 / 4000.0;

TEST(WignerVille, SinusoidPeaksAtItsFrequency) {
  const int N = 600;
  Eigen::MatrixXd x(N, 1);
  for (int k = 0; k < N; ++k) x(k, 0) = std::sin(2 * std::numbers::pi * 250.0 * k * kT);
  const WignerVille w = wigner_ville(Signal(x, kT), 64);
  ASSERT_EQ(w.frequencies_hz.size(), 256);  // M = 2^8 ≥ 129
  EXPECT_NEAR(w.frequencies_hz(255), 2000.0 * 255.0 / 256.0, 1e-9);
  // The distribution of a real signal carries the interference term −cos(2ωk)/2 at f = 0
  // (positive × negative frequency); averaged over time it vanishes and f₀ remains.
  const Eigen::VectorXd average = w.values.middleCols(100, 400).rowwise().mean();
  Eigen::Index peak = 0;
  average.maxCoeff(&peak);
  EXPECT_NEAR(w.frequencies_hz(peak), 250.0, 0.5 / (2 * 256 * kT) + 1e-9);
}

TEST(WignerVille, EqualsTheDefiningSum) {
  Eigen::MatrixXd x(100, 1);
  for (int k = 0; k < 100; ++k) x(k, 0) = std::sin(0.3 * k) + 0.5 * std::cos(1.7 * ((k * k) % 7));
  const Signal e(x, kT);
  const WignerVille w = wigner_ville(e, 8);
  const int k = 40;
  for (int m : {0, 3, 17}) {
    const double omega = std::numbers::pi * m / 32.0;  // M = 32 for N_W = 8
    double sum = 0;
    for (int tau = -8; tau <= 8; ++tau) sum += e.samples()(k - tau, 0) * e.samples()(k + tau, 0) * std::cos(2 * omega * tau);
    EXPECT_NEAR(w.values(m, k), sum / std::numbers::pi, 1e-12);
  }
}

TEST(AlphaSegments, FindsHighFrequencyBurstsAndMergesChannels) {
  // Two channels: low-frequency error everywhere, sharp bursts (1.5 kHz) at 30 ms on both
  // channels and at 70 ms on channel 1 only.
  const int N = 480;
  Eigen::MatrixXd e(N, 2);
  for (int k = 0; k < N; ++k) {
    const double t = k * kT;
    for (int c = 0; c < 2; ++c) {
      e(k, c) = 1e-7 * std::sin(2 * std::numbers::pi * 20.0 * t + c);
      auto burst = [&](double t0) { return 2e-7 * std::exp(-std::pow((t - t0) / 0.0005, 2)) * std::sin(2 * std::numbers::pi * 1500.0 * t); };
      e(k, c) += burst(0.030);
      if (c == 1) e(k, c) += burst(0.070);
    }
  }
  const auto segments = detect_alpha_segments(Signal(e, kT), 32, SegmentDetection{300.0});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(segments[0].time_s, 0.030, 0.001);
  EXPECT_EQ(segments[0].channels.size(), 2u);
  EXPECT_NEAR(segments[1].time_s, 0.070, 0.001);
  EXPECT_EQ(segments[1].channels, std::vector<int>{1});
  EXPECT_GT(segments[0].frequency_hz, 1400.0);
  EXPECT_TRUE(testing::throws_invalid([&] { detect_alpha_segments(Signal(e, kT), 32, SegmentDetection{2500.0}); }, "lti_bandwidth_hz"));
  EXPECT_TRUE(testing::throws_invalid([&] { wigner_ville(Signal(e, kT), 300); }, "window"));
}

}  // namespace
}  // namespace fftune
