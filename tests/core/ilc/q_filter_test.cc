#include "core/ilc/q_filter.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/ilc/bandwidth_profile.h"
#include "core/stage/virtual_stage.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1.0 / 4000.0;

TEST(GaussianQ, HalfPowerAtTheBandwidthAndZeroPhase) {
  // Seed 002 eq. 15 at S = 4 kHz, N_Q = 50 (Fig. 9): |Q(e^{jΩT})| = 1/√2 — exactly in the
  // continuous limit; the sampled Gaussian is within 0.2 % while its standard deviation is at
  // least a sample (Ω ≤ S/8), within 1 % at Ω = S/5 (aliasing of its spectrum).
  for (double bw : {100.0, 300.0, 800.0}) {
    const QFilter q = QFilter::gaussian(bw, 50, kT);
    const double tol = bw <= 500.0 ? 2e-3 : 1e-2;
    EXPECT_NEAR(q.frequency_response(Eigen::VectorXd::Constant(1, bw))(0), 1.0 / std::sqrt(2.0), tol) << bw;
    EXPECT_NEAR(q.half_power_hz(), bw, tol * bw);
    // Zero phase: the complex DTFT of the taps has no imaginary part.
    const Eigen::VectorXd t = q.taps();
    std::complex<double> h = 0;
    const double w = 2 * std::numbers::pi * 0.37 * bw * kT;
    for (int i = -50; i <= 50; ++i) h += t(i + 50) * std::exp(std::complex<double>(0, -w * i));
    EXPECT_LT(std::abs(h.imag()), 1e-15);
    EXPECT_NEAR(t.sum(), 1.0, 1e-14);
  }
}

TEST(GaussianQ, TapsAreEq15) {
  const double bw = 300.0, S = 4000.0;
  const Eigen::VectorXd t = gaussian_taps(bw, 5, kT);
  double norm = 0;
  for (int r = -5; r <= 5; ++r) norm += std::exp(-r * r * std::pow(2 * std::numbers::pi * bw, 2) / (S * S * std::log(4.0)));
  for (int i = -5; i <= 5; ++i) {
    EXPECT_NEAR(t(i + 5), std::exp(-i * i * std::pow(2 * std::numbers::pi * bw, 2) / (S * S * std::log(4.0))) / norm, 1e-15);
  }
}

TEST(QFilter, EndsPassAConstantAndInteriorIsTheFir) {
  const QFilter q = QFilter::gaussian(200.0, 20, kT);
  const Signal c(Eigen::MatrixXd::Constant(100, 2, 3.5), kT);
  EXPECT_LT((q.apply(c).samples().array() - 3.5).abs().maxCoeff(), 1e-14);  // renormalized ends
  Eigen::MatrixXd impulse = Eigen::MatrixXd::Zero(100, 1);
  impulse(50, 0) = 1.0;
  const Eigen::VectorXd y = q.apply(Signal(impulse, kT)).samples().col(0);
  const Eigen::VectorXd t = q.taps();
  for (int i = -20; i <= 20; ++i) EXPECT_NEAR(y(50 + i), t(20 + i), 1e-16);
}

TEST(QFilter, LtvWithAConstantProfileEqualsTheLti) {
  const Signal u(seeded_normal(400, 2, 5), kT);
  const QFilter lti = QFilter::gaussian(300.0, 30, kT);
  const QFilter ltv = QFilter::gaussian_ltv(Eigen::VectorXd::Constant(400, 300.0), 30, kT);
  EXPECT_TRUE(ltv.is_time_varying());
  EXPECT_LT((lti.apply(u).samples() - ltv.apply(u).samples()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(QFilter, FromCausalIsTheSquaredMagnitude) {
  // h = 0.2/(1 − 0.8 z^{-1}): Q = |H|² once the support holds the impulse response.
  const auto h = TransferFunction::discrete(Eigen::Vector2d(0.2, 0.0), Eigen::Vector2d(1.0, -0.8), kT);
  const QFilter q = QFilter::from_causal(h, 200);
  for (double f : {10.0, 150.0, 900.0}) {
    const std::complex<double> H = h.frequency_response(Eigen::VectorXd::Constant(1, f))(0);
    EXPECT_NEAR(q.frequency_response(Eigen::VectorXd::Constant(1, f))(0), std::norm(H) / std::norm(h.dc_gain()), 1e-12);
  }
  const QFilter bw = QFilter::butterworth(250.0, 2, 200, kT);
  EXPECT_NEAR(bw.half_power_hz(), 250.0, 1e-6);
}

TEST(QFilter, BadArgumentsAreNamed) {
  EXPECT_TRUE(testing::throws_invalid([] { QFilter::gaussian(0.0, 50, kT); }, "bandwidth_hz"));
  EXPECT_TRUE(testing::throws_invalid([] { QFilter::gaussian(2500.0, 50, kT); }, "bandwidth_hz", "Nyquist"));
  EXPECT_TRUE(testing::throws_invalid([] { QFilter::gaussian(100.0, 0, kT); }, "support"));
  Eigen::VectorXd p = Eigen::VectorXd::Constant(10, 100.0);
  p(3) = -1.0;
  EXPECT_TRUE(testing::throws_invalid([&] { QFilter::gaussian_ltv(p, 2, kT); }, "profile", "sample 3"));
  const QFilter q = QFilter::gaussian_ltv(Eigen::VectorXd::Constant(10, 100.0), 2, kT);
  EXPECT_TRUE(testing::throws_invalid([&] { q.apply(Signal::zeros(11, 1, kT)); }, "signal", "profile"));
}

TEST(BandwidthProfile, BetaAlphaWindowsAndSmoothRamps) {
  BandwidthProfileSpec spec{240.0, {{0.010, 1500.0, 7}, {0.020, 1200.0, 5}}, 0};
  const Eigen::VectorXd raw = bandwidth_profile(spec, 200, kT);
  EXPECT_EQ(raw(0), 240.0);
  EXPECT_EQ(raw(40), 1500.0);  // 0.010 s = sample 40, N_α = 7: samples 37 … 43
  EXPECT_EQ(raw(37), 1500.0);
  EXPECT_EQ(raw(43), 1500.0);
  EXPECT_EQ(raw(36), 240.0);
  EXPECT_EQ(raw(80), 1200.0);
  spec.smoothing_samples = 5;
  const Eigen::VectorXd smooth = bandwidth_profile(spec, 200, kT);
  double max_step = 0;
  for (int k = 1; k < 200; ++k) max_step = std::max(max_step, std::abs(smooth(k) - smooth(k - 1)));
  EXPECT_LE(max_step, (1500.0 - 240.0) / 5 + 1e-9);  // ramps, no jumps
  EXPECT_NEAR(smooth(40), 1500.0, 1e-9);
  spec.segments[0].bandwidth_hz = 2100.0;
  EXPECT_TRUE(testing::throws_invalid([&] { bandwidth_profile(spec, 200, kT); }, "segments[0].bandwidth_hz", "Nyquist"));
  spec.segments[0] = {1.0, 1000.0, 7};
  EXPECT_TRUE(testing::throws_invalid([&] { bandwidth_profile(spec, 200, kT); }, "segments[0].time_s"));
}

}  // namespace
}  // namespace fftune
