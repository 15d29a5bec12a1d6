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
  // On the analytic signal e^{iω₀k} the lag product is e^{i2ω₀τ}: every interior column peaks
  // at f₀ (no interference term at 0 or at Nyquist, no mirror at fs/2 − f₀ = 1750 Hz).
  for (int k : {100, 300, 499}) {
    Eigen::Index peak = 0;
    w.values.col(k).maxCoeff(&peak);
    EXPECT_NEAR(w.frequencies_hz(peak), 250.0, 0.5 / (2 * 256 * kT) + 1e-9) << k;
    EXPECT_LT(std::abs(w.values(256 - 32, k)), 0.01 * w.values(peak, k)) << k;  // 1750 Hz
  }
}

TEST(WignerVille, EqualsTheDefiningSumOnTheAnalyticSignal) {
  // Zero mean and zero at both ends, so the first-order wrap of the FFT's circular Hilbert kernel
  // (≈ 2/(πL) Σ x over the extended signal) vanishes; what is left is of order N/L² relative
  // (L = 512 here): the 2e-4 tolerance on W of order 1.
  const int N = 100, window = 8;
  Eigen::VectorXd raw(N), bell(N);
  for (int k = 0; k < N; ++k) {
    bell(k) = std::pow(std::sin(std::numbers::pi * k / (N - 1)), 2);
    raw(k) = bell(k) * (std::sin(0.3 * k) + 0.5 * std::cos(1.7 * ((k * k) % 7)));
  }
  Eigen::MatrixXd x(N, 1);
  x.col(0) = raw - (raw.sum() / bell.sum()) * bell;
  const Signal e(x, kT);
  const WignerVille w = wigner_ville(e, window);
  // The extension the header states: held N_W samples, raised-cosine taper over N_W more.
  const int P = 2 * window;
  Eigen::VectorXd ext = Eigen::VectorXd::Zero(N + 2 * P);
  ext.segment(P, N) = x.col(0);
  for (int d = 1; d <= P; ++d) {
    const double taper = d <= window ? 1.0 : 0.5 * (1.0 + std::cos(std::numbers::pi * (d - window) / window));
    ext(P - d) = taper * x(0, 0);
    ext(P + N - 1 + d) = taper * x(N - 1, 0);
  }
  const Eigen::VectorXcd z = testing::slow_analytic_signal(ext);
  for (int k : {0, 40, N - 1}) {
    for (int m : {0, 3, 17, 31}) {
      const double omega = std::numbers::pi * m / 32.0;  // M = 32 for N_W = 8
      std::complex<double> sum = 0;
      for (int tau = -window; tau <= window; ++tau)
        sum += z(P + k + tau) * std::conj(z(P + k - tau)) * std::exp(std::complex<double>(0, -2 * omega * tau));
      EXPECT_NEAR(w.values(m, k), sum.real() / std::numbers::pi, 2e-4) << "k " << k << ", m " << m;
      EXPECT_NEAR(sum.imag(), 0.0, 1e-12);
    }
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

// --- Bursts at known times and frequencies (fs = 5 kHz) -------------------------------------
// x(t) = A exp(−(t − t0)²/σ²) sin(2π f0 t): its analytic signal is −i A env(t) e^{i2πf0t}
// (Bedrosian: the envelope's spectrum, σ_f = 1/(2πσ) = 53 Hz, lies below f0), so at t0
// W(t0, f) = (A² s/π) √(π/2) exp(−σ²(2π(f − f0))²/2), s = σ/T: a Gaussian in f centred on f0
// that falls to a fraction q at f0 ± √(2 ln(1/q))/(2πσ).
constexpr double kFs = 5000.0, kT5 = 1.0 / kFs, kSigma = 0.003;

double burst(double t, double t0, double f0, double amplitude = 1e-7) {
  return amplitude * std::exp(-std::pow((t - t0) / kSigma, 2)) * std::sin(2 * std::numbers::pi * f0 * t);
}

Eigen::Index argmax_at(const WignerVille& w, Eigen::Index k) {
  Eigen::Index m = 0;
  w.values.col(k).maxCoeff(&m);
  return m;
}

TEST(WignerVille, BinsMeanWhatTheySayAcrossTheBand) {
  // One burst at a time; 500, 1200 and 2000 Hz have mirrors about fs/4 at 2000, 1300 and 500 Hz.
  const int N = 1000, window = 64;
  for (double f0 : {500.0, 1200.0, 2000.0}) {
    Eigen::MatrixXd x(N, 1);
    for (int k = 0; k < N; ++k) x(k, 0) = burst(k * kT5, 0.1, f0);
    const WignerVille w = wigner_ville(Signal(x, kT5), window);
    const double bin = w.frequencies_hz(1) - w.frequencies_hz(0);
    ASSERT_NEAR(bin, kFs / (2 * 256), 1e-9);
    const Eigen::Index k0 = 500;
    EXPECT_NEAR(w.frequencies_hz(argmax_at(w, k0)), f0, bin + 1e-9) << f0 << " Hz";
    // The whole column is the closed-form Gaussian centred on f0: nothing at the mirror
    // fs/2 − f0, nor at 0 or Nyquist (the real-signal interference terms).
    const double s = kSigma / kT5, peak = 1e-14 * s / std::numbers::pi * std::sqrt(std::numbers::pi / 2);
    for (Eigen::Index m = 0; m < w.frequencies_hz.size(); ++m) {
      const double expected = peak * std::exp(-std::pow(kSigma * 2 * std::numbers::pi * (w.frequencies_hz(m) - f0), 2) / 2);
      ASSERT_NEAR(w.values(m, k0), expected, 1e-3 * peak) << f0 << " Hz, bin " << w.frequencies_hz(m) << " Hz";
    }
  }
}

TEST(AlphaSegments, BurstsFoundAtTheirTimesAndFrequenciesAndTheLowOneNot) {
  // fs = 5 kHz, Ω*_LTI = 300 Hz: bursts at 500 Hz (0.10 s), 1200 Hz (0.25 s), 150 Hz (0.40 s)
  // over a 20 Hz error everywhere. The 150 Hz burst has 0.2 % of its energy above 300 Hz and must
  // not be an α-segment; the others are found at t0 (± 2 samples), their largest W at f0 (± one
  // bin) and their top at f0 + √(2 ln 10)/(2πσ) (the fraction 0.1 of the rule; ± one bin).
  const int N = 2500, window = 64;
  Eigen::MatrixXd e(N, 1);
  for (int k = 0; k < N; ++k) {
    const double t = k * kT5;
    e(k, 0) = 1e-7 * std::sin(2 * std::numbers::pi * 20.0 * t) + burst(t, 0.10, 500.0) + burst(t, 0.25, 1200.0) + burst(t, 0.40, 150.0);
  }
  SegmentDetection rule{300.0};
  const auto segments = detect_alpha_segments(Signal(e, kT5), window, rule);
  const double bin = kFs / (2 * 256);
  const double spread = std::sqrt(2 * std::log(1 / rule.frequency_fraction)) / (2 * std::numbers::pi * kSigma);
  ASSERT_EQ(segments.size(), 2u);
  const double t0[] = {0.10, 0.25}, f0[] = {500.0, 1200.0};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(segments[i].time_s, t0[i], 2 * kT5 + 1e-12);
    EXPECT_NEAR(segments[i].peak_frequency_hz, f0[i], bin + 1e-9);
    EXPECT_NEAR(segments[i].frequency_hz, f0[i] + spread, bin + 1e-9);
    EXPECT_LT(segments[i].start_s, t0[i]);
    EXPECT_GT(segments[i].end_s, t0[i]);
  }
}

}  // namespace
}  // namespace fftune
