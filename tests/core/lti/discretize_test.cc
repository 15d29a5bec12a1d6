#include "core/lti/discretize.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/dai_parameters.h"
#include "core/presets/presets.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;

TEST(DiscretizeZoh, DoubleIntegratorMatchesClosedForm) {
  // ẍ = u: A_d = [1 T; 0 1], B_d = [T²/2; T] (singular A: no A^{-1} involved).
  const double T = 2e-4;
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const auto c = StateSpace::continuous(A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0), Eigen::MatrixXd::Zero(1, 1));
  const StateSpace d = discretize_zoh(c, T);
  EXPECT_NEAR(d.A()(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(d.A()(0, 1), T, 1e-18);
  EXPECT_NEAR(d.A()(1, 0), 0.0, 1e-18);
  EXPECT_NEAR(d.B()(0, 0), T * T / 2, 1e-20);
  EXPECT_NEAR(d.B()(1, 0), T, 1e-18);
  // Transfer function T²(z + 1)/(2 (z − 1)²), seed 000 eq. 20 with m = 1.
  const std::complex<double> z(0.3, 0.7);
  EXPECT_LT(std::abs(d.evaluate(z)(0, 0) - T * T * (z + 1.0) / (2.0 * (z - 1.0) * (z - 1.0))), 1e-15);
}

TEST(DiscretizeZoh, FirstOrderLagMatchesClosedForm) {
  const double a = 300.0, T = 1e-3;
  const auto c = StateSpace::continuous(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Ones(1, 1),
                                        Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Zero(1, 1));
  const StateSpace d = discretize_zoh(c, T);
  EXPECT_NEAR(d.A()(0, 0), std::exp(-a * T), 1e-15);
  EXPECT_NEAR(d.B()(0, 0), (1.0 - std::exp(-a * T)) / a, 1e-17);
  EXPECT_NEAR(d.dc_gain()(0, 0), 1.0, 1e-13);  // ZOH preserves the DC gain
}

TEST(Pade, SecondOrderCoefficientsAreSeed000Eq11) {
  const double tau = 5e-4;
  const TransferFunction p = pade(tau, 2);
  // (1 − sτ/2 + s²τ²/12)/(1 + sτ/2 + s²τ²/12) in descending powers.
  EXPECT_NEAR(p.num()(0), tau * tau / 12, 1e-22);
  EXPECT_NEAR(p.num()(1), -tau / 2, 1e-18);
  EXPECT_NEAR(p.num()(2), 1.0, 1e-15);
  EXPECT_NEAR(p.den()(1), tau / 2, 1e-18);
}

TEST(Pade, ApproximationErrorShrinksWithOrderAsTaylorPredicts) {
  const double tau = 1e-3;
  const double f = 20.0;  // ωτ = 0.126
  const std::complex<double> exact = std::exp(std::complex<double>(0, -2 * std::numbers::pi * f * tau));
  // Each order gains two powers of ωτ (until rounding, ~1e-16, is reached at order 5).
  double previous = 1.0;
  for (int order = 1; order <= 4; ++order) {
    const double err = std::abs(pade(tau, order).frequency_response(Eigen::VectorXd::Constant(1, f))(0) - exact);
    EXPECT_LT(err, previous * 0.01) << "order " << order;
    previous = err;
  }
  EXPECT_LT(previous, 1e-13);
}

TEST(Pade, RejectsBadArguments) {
  EXPECT_TRUE(throws_invalid([] { pade(-1e-3, 2); }, "delay_s"));
  EXPECT_TRUE(throws_invalid([] { pade(1e-3, 0); }, "pade_order"));
  EXPECT_TRUE(throws_invalid([] { pade(1e-3, 11); }, "pade_order"));
}

TEST(DiscretizeZoh, DelayedTransferFunctionUsesPade) {
  // 1/(s + 50) with τ = 3 ms, order 3: equals series(Padé, lag) discretized.
  const auto G = TransferFunction::continuous(Eigen::VectorXd::Ones(1), Eigen::Vector2d(1, 50), 3e-3);
  const StateSpace d = discretize_zoh(G, 1e-3, 3);
  EXPECT_EQ(d.states(), 4);
  // It is exactly the ZOH of (Padé · lag): same response as discretizing the series connection.
  const StateSpace manual = discretize_zoh(series(to_state_space(pade(3e-3, 3)),
                                                  to_state_space(TransferFunction::continuous(Eigen::VectorXd::Ones(1),
                                                                                              Eigen::Vector2d(1, 50)))),
                                           1e-3);
  const Eigen::VectorXd f = (Eigen::VectorXd(3) << 1.0, 50.0, 400.0).finished();
  EXPECT_LT((d.frequency_response_siso(f) - manual.frequency_response_siso(f)).cwiseAbs().maxCoeff(), 1e-13);
  // τ = 3 T, so the exact ZOH equivalent of the delayed lag is z^{-3} (1 − e^{−50T})/(50 (z − e^{−50T})).
  // Padé-then-ZOH (seed 000 eq. 11) is not that: the Padé all-pass has a direct feedthrough whose
  // step response aliases; at 1 Hz the two agree to ~1e-4, as Padé + ZOH is a low-frequency model.
  const double T = 1e-3, a = std::exp(-50 * T);
  const std::complex<double> z = TimeBase::discrete(T).frequency_point(1.0);
  const std::complex<double> exact = std::pow(z, -3) * (1 - a) / (50.0 * (z - a));
  const std::complex<double> H = d.frequency_response_siso(Eigen::VectorXd::Constant(1, 1.0))(0);
  EXPECT_LT(std::abs(H - exact), 1e-4 * std::abs(exact));
  EXPECT_TRUE(throws_invalid([&] { discretize_zoh(G, 1e-3, 0); }, "pade_order"));
}

/// Least-squares fit of h(s) = Σ_k c_k s^k, k = 0…K−1, to complex samples (real coefficients),
/// with s scaled by s0 for conditioning. Returns c in unscaled units.
Eigen::VectorXd fit_real_polynomial(const Eigen::VectorXcd& s, const Eigen::VectorXcd& h, int K, double s0) {
  const Eigen::Index n = s.size();
  Eigen::MatrixXd A(2 * n, K);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::complex<double> p = 1.0;
    for (int k = 0; k < K; ++k) {
      A(i, k) = p.real();
      A(n + i, k) = p.imag();
      p *= s(i) / s0;
    }
    b(i) = h(i).real();
    b(n + i) = h(i).imag();
  }
  Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  for (int k = 0; k < K; ++k) c(k) /= std::pow(s0, k);
  return c;
}

// Seed 000 eq. 5 and 10: the inverse of the ZOH-discretized plant with the Padé delay expands
// at low frequency as m s² + m(τ + T/2) s³ + m(12 + T²ω² + 6Tτω² + 6τ²ω²)/(12ω²) s⁴ + ….
// Checked by fitting the discretized model's own frequency response, not by the formula.
TEST(DiscretizeZoh, Seed000PlantInverseHasMassAndDelayCoefficients) {
  const AxisModel axis = dai_double_mass();
  const double T = dai::kSampleTimeS, tau = dai::kDelaySamples * T;
  const double m = dai::kMass1Kg + dai::kMass2Kg, w = 2 * std::numbers::pi * dai::kResonanceHz;
  const int n = 60;
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(n, 1.0, 60.0);
  const Eigen::VectorXcd G = axis.plant.frequency_response_siso(f);
  Eigen::VectorXcd s(n), h(n);
  for (int i = 0; i < n; ++i) {
    s(i) = std::complex<double>(0, 2 * std::numbers::pi * f(i));
    h(i) = 1.0 / (G(i) * s(i) * s(i));  // G^{-1}/s² = c2 + c3 s + c4 s² + …
  }
  const Eigen::VectorXd c = fit_real_polynomial(s, h, 6, 2 * std::numbers::pi * 60.0);
  EXPECT_NEAR(c(0), m, 1e-6 * m);                         // s²: m = 25 kg
  EXPECT_NEAR(c(1), m * (tau + T / 2), 1e-5 * m * (tau + T / 2));  // s³: m(τ + T/2) = 0.015 kg s
  const double s4 = m * (12 + T * T * w * w + 6 * T * tau * w * w + 6 * tau * tau * w * w) / (12 * w * w);
  EXPECT_NEAR(c(2), s4, 1e-3 * s4);                       // s⁴: eq. 10, 5.75e-6 kg s²
}


/// A PID with filtered derivative and a lightly damped notch, 5 states: a controller of the
/// kind a lab enters in s (issue 18 item 5).
StateSpace pid_notch_continuous() {
  const double wc = 2 * std::numbers::pi * 80.0, wn = 2 * std::numbers::pi * 300.0;
  const TransferFunction pid = TransferFunction::continuous((Eigen::VectorXd(3) << 1.0 / (wc / 3), 1.0 + wc / 5 / (wc / 3), wc / 5).finished() * 1e4,
                                                            (Eigen::VectorXd(3) << 1.0 / (3 * wc), 1.0, 0.0).finished());
  const TransferFunction notch = TransferFunction::continuous((Eigen::VectorXd(3) << 1.0, 2 * 0.02 * wn, wn * wn).finished(),
                                                              (Eigen::VectorXd(3) << 1.0, 2 * 0.5 * wn, wn * wn).finished());
  return series(to_state_space(pid), to_state_space(notch));
}

TEST(DiscretizeTustin, EqualsTheBilinearSubstitutionAtEveryPoint) {
  const double T = 1e-4;
  const StateSpace c = pid_notch_continuous();
  const StateSpace d = discretize_tustin(c, T);
  ASSERT_EQ(d.states(), c.states());
  for (const std::complex<double> z : {std::complex<double>(0.3, 0.7), std::polar(1.0, 0.05), std::polar(1.0, 2.9), std::complex<double>(-2.0, 0.1)}) {
    const std::complex<double> s = 2.0 / T * (z - 1.0) / (z + 1.0);
    const std::complex<double> expected = c.evaluate(s)(0, 0);
    EXPECT_LT(std::abs(d.evaluate(z)(0, 0) - expected), 1e-11 * std::abs(expected)) << z;
  }
}

TEST(DiscretizeTustin, PrewarpedResponseIsExactAtThePrewarpFrequency) {
  const double T = 5e-4, fw = 300.0;  // the notch frequency, 30 % of Nyquist: plain Tustin moves it
  const StateSpace c = pid_notch_continuous();
  const Eigen::VectorXd f = Eigen::VectorXd::Constant(1, fw);
  const std::complex<double> exact = c.frequency_response_siso(f)(0);
  const std::complex<double> warped = discretize_tustin(c, T, fw).frequency_response_siso(f)(0);
  const std::complex<double> plain = discretize_tustin(c, T).frequency_response_siso(f)(0);
  EXPECT_LT(std::abs(warped - exact), 1e-10 * std::abs(exact));
  EXPECT_GT(std::abs(plain - exact), 0.1 * std::abs(exact));  // the notch's depth is lost without prewarp
}

TEST(DiscretizeTustin, KeepsAnIntegratorExactlyAtZOne) {
  const auto integrator = StateSpace::continuous(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Ones(1, 1),
                                                 Eigen::MatrixXd::Constant(1, 1, 50.0), Eigen::MatrixXd::Zero(1, 1));
  const StateSpace d = discretize_tustin(integrator, 1e-3);
  EXPECT_EQ(d.A()(0, 0), 1.0);
  // 50/s → 50 (T/2) (z + 1)/(z − 1).
  const std::complex<double> z(0.2, 0.9);
  EXPECT_LT(std::abs(d.evaluate(z)(0, 0) - 50.0 * 0.5e-3 * (z + 1.0) / (z - 1.0)), 1e-13);
}

TEST(DiscretizeTustin, RejectsAPoleAtTwoOverTAndABadPrewarp) {
  const double T = 1e-3;
  const auto at_alpha = StateSpace::continuous(Eigen::MatrixXd::Constant(1, 1, 2.0 / T), Eigen::MatrixXd::Ones(1, 1),
                                               Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_TRUE(throws_invalid([&] { discretize_tustin(at_alpha, T); }, "system", "z = ∞"));
  EXPECT_TRUE(throws_invalid([&] { discretize_tustin(pid_notch_continuous(), T, 500.0); }, "prewarp_hz", "Nyquist"));
  EXPECT_TRUE(throws_invalid([&] { discretize_tustin(pid_notch_continuous(), T, -1.0); }, "prewarp_hz"));
  EXPECT_TRUE(throws_invalid([&] { discretize_tustin(discretize_zoh(pid_notch_continuous(), T), T); }, "system"));
}

// Matched pole–zero on closed forms: a lead k (s + a)/(s + b) keeps its DC gain k a/b with its
// zero and pole at e^{−aT}, e^{−bT}; a second-order low-pass ω²/(s² + 2ζωs + ω²) gets its poles at
// e^{pT}, one of its two zeros at infinity at z = −1 (the other stays: strictly proper) and DC gain
// 1; a PI kp (s + ki)/s keeps its integrator at z = 1 and matches |C| at ω₀ = 10⁻³ π/T.
TEST(DiscretizeMatched, MapsPolesAndZerosByTheExponentialAndMatchesTheGain) {
  const double T = 1e-4, k = 3.0, a = 2 * std::numbers::pi * 50, b = 2 * std::numbers::pi * 500;
  const StateSpace lead = to_state_space(TransferFunction::continuous(Eigen::Vector2d(k, k * a), Eigen::Vector2d(1.0, b)));
  const Zpk dl = to_zpk(discretize_matched(lead, T));
  ASSERT_EQ(dl.zeros().size(), 1);
  ASSERT_EQ(dl.poles().size(), 1);
  EXPECT_NEAR(dl.zeros()(0).real(), std::exp(-a * T), 1e-12);
  EXPECT_NEAR(dl.poles()(0).real(), std::exp(-b * T), 1e-12);
  EXPECT_NEAR(std::real(dl.evaluate(1.0)), k * a / b, 1e-12 * k);
  const double w = 2 * std::numbers::pi * 800, zeta = 0.3;
  const StateSpace lp = to_state_space(TransferFunction::continuous(Eigen::VectorXd::Constant(1, w * w), Eigen::Vector3d(1.0, 2 * zeta * w, w * w)));
  const StateSpace dlp = discretize_matched(lp, T);
  const Zpk z = to_zpk(dlp);
  ASSERT_EQ(z.zeros().size(), 1);
  EXPECT_NEAR(std::abs(z.zeros()(0) + 1.0), 0.0, 1e-9);
  ASSERT_EQ(z.poles().size(), 2);
  const std::complex<double> p(-zeta * w, w * std::sqrt(1 - zeta * zeta));
  const std::complex<double> pd = std::exp(p * T);
  EXPECT_LT(std::min(std::abs(z.poles()(0) - pd), std::abs(z.poles()(1) - pd)), 1e-10);
  EXPECT_NEAR(dlp.evaluate(1.0)(0, 0).real(), 1.0, 1e-10);
  EXPECT_EQ(dlp.D()(0, 0), 0.0);  // strictly proper
  const double kp = 2.0, ki = 2 * std::numbers::pi * 20;
  const StateSpace pi = to_state_space(TransferFunction::continuous(Eigen::Vector2d(kp, kp * ki), Eigen::Vector2d(1.0, 0.0)));
  const StateSpace dpi = discretize_matched(pi, T);
  const Zpk zpi = to_zpk(dpi);
  ASSERT_EQ(zpi.poles().size(), 1);
  EXPECT_NEAR(std::abs(zpi.poles()(0) - 1.0), 0.0, 1e-12);
  const double w0 = 1e-3 * std::numbers::pi / T;
  EXPECT_NEAR(std::abs(dpi.evaluate(std::polar(1.0, w0 * T))(0, 0)), std::abs(pi.evaluate(std::complex<double>(0, w0))(0, 0)),
              1e-9 * std::abs(pi.evaluate(std::complex<double>(0, w0))(0, 0)));
}

TEST(DiscretizeMatched, RefusesWhatItCannotMap) {
  const double T = 1e-3;
  EXPECT_TRUE(throws_invalid([&] { discretize_matched(discretize_zoh(pid_notch_continuous(), T), T); }, "system", "continuous"));
  const StateSpace two_by_two = StateSpace::continuous(-Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(2, 2),
                                                       Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 2));
  EXPECT_TRUE(throws_invalid([&] { discretize_matched(two_by_two, T); }, "system", "SISO"));
}

}  // namespace
}  // namespace fftune
