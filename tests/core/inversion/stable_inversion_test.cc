#include "core/inversion/stable_inversion.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/presets.h"
#include "core/signal/filter.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;
const double kT = 1e-3;

/// A smooth bump on [a, b) of N samples (zero elsewhere), one column per phase.
Signal bumps(Eigen::Index N, int channels, double T) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(N, channels);
  for (int c = 0; c < channels; ++c) {
    const Eigen::Index a = N / 5 + 10 * c, b = 3 * N / 5 + 15 * c;
    for (Eigen::Index k = a; k < b; ++k) {
      const double t = static_cast<double>(k - a) / static_cast<double>(b - a);
      x(k, c) = std::pow(std::sin(std::numbers::pi * t), 4) * (1.0 + 0.3 * std::sin(7.0 * t + c));
    }
  }
  return Signal(x, T);
}

StateSpace nmp_siso() {
  Eigen::VectorXcd z(2), p(4);
  z << 1.5, -0.5;  // one zero outside the unit circle
  p << 0.6, std::complex<double>(0.5, 0.3), std::complex<double>(0.5, -0.3), 0.2;
  return to_state_space(Zpk(z, p, 0.8, TimeBase::discrete(kT)));
}

TEST(StableInversion, ReproducesInputForNonMinimumPhasePlant) {
  const StateSpace P = nmp_siso();
  const StableInverse inv = stable_inverse(P);
  EXPECT_EQ(inv.unstable_modes, 1);
  EXPECT_EQ(inv.preview_steps(0), 2);
  const Signal theta = bumps(600, 1, kT);
  const Signal zeta = apply_stable_inverse(inv, theta);
  const Signal back = filter_causal(P, zeta);
  EXPECT_LT((back.samples() - theta.samples()).cwiseAbs().maxCoeff(), 1e-9 * theta.samples().cwiseAbs().maxCoeff());
  // The inverse is bounded: an unstable causal inverse would have grown like 1.5^k.
  EXPECT_LT(zeta.samples().cwiseAbs().maxCoeff(), 1e3);
}

TEST(StableInversion, OneStepInverseMatchesSeed002Formula) {
  // D = 0, rank(CB) = n: A_i = A − B (CB)^{-1} C A, B_i = B (CB)^{-1}, C_i = −(CB)^{-1} C A, D_i = (CB)^{-1}.
  const StateSpace P = nmp_siso();
  ASSERT_EQ(P.relative_degree(), 2);
  Eigen::Matrix2d A;
  A << 0.5, 0.2, -0.1, 0.7;
  const auto G = StateSpace::discrete(A, Eigen::Matrix2d::Identity(), (Eigen::Matrix2d() << 1, 0.5, 0.2, 1).finished(),
                                      Eigen::Matrix2d::Zero(), kT);
  const DelayedInverse d = delayed_inverse(G);
  const Eigen::Matrix2d CBi = (G.C() * G.B()).inverse();
  const auto formula = StateSpace::discrete(G.A() - G.B() * CBi * G.C() * G.A(), G.B() * CBi, -CBi * G.C() * G.A(), CBi, kT);
  // The returned realization is balanced (a similarity transform): compare transfer functions.
  for (std::complex<double> z : {std::complex<double>(0.3, 0.9), std::complex<double>(-2.0, 0.5)}) {
    EXPECT_LT((d.filter.evaluate(z) - formula.evaluate(z)).norm(), 1e-12 * formula.evaluate(z).norm());
    // and it is a one-step delayed inverse: P_inv(z) P(z) = z^{-1} I.
    EXPECT_LT((d.filter.evaluate(z) * G.evaluate(z) - Eigen::Matrix2cd::Identity() / z).norm(), 1e-12);
  }
  EXPECT_EQ(d.preview_steps, Eigen::Vector2i(1, 1));
}

TEST(StableInversion, ReproducesInputForCoupledMimoPlantWithNmpZero) {
  const TimeBase tb = TimeBase::discrete(kT);
  Eigen::VectorXcd z1(1), p1(2), z2(1), p2(2);
  z1 << 1.8;
  p1 << 0.5, 0.7;
  z2 << -0.3;
  p2 << std::complex<double>(0.6, 0.3), std::complex<double>(0.6, -0.3);
  const StateSpace diag = append({to_state_space(Zpk(z1, p1, 1.0, tb)), to_state_space(Zpk(z2, p2, 2.0, tb))});
  Eigen::Matrix2d L, R;
  L << 1.0, 0.4, -0.3, 1.0;
  R << 0.7, 0.2, 0.5, 1.1;
  const StateSpace P = series(series(StateSpace::gain(R, tb), diag), StateSpace::gain(L, tb));
  const StableInverse inv = stable_inverse(P);
  EXPECT_EQ(inv.unstable_modes, 1);
  const Signal theta = bumps(500, 2, kT);
  const Signal back = filter_causal(P, apply_stable_inverse(inv, theta));
  EXPECT_LT((back.samples() - theta.samples()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(StableInversion, HandlesDifferentRelativeDegreesPerOutput) {
  const TimeBase tb = TimeBase::discrete(kT);
  Eigen::VectorXcd z1(1), p1(2), p2(3);
  z1 << 2.5;
  p1 << 0.5, 0.7;
  p2 << 0.4, 0.6, 0.8;  // relative degree 3
  const StateSpace diag = append({to_state_space(Zpk(z1, p1, 1.0, tb)), to_state_space(Zpk(Eigen::VectorXcd(0), p2, 0.5, tb))});
  const StateSpace P = series(StateSpace::gain((Eigen::Matrix2d() << 1.0, 0.3, -0.4, 0.9).finished(), tb), diag);
  const StableInverse inv = stable_inverse(P);
  EXPECT_EQ(inv.preview_steps, Eigen::Vector2i(1, 3));
  const Signal theta = bumps(400, 2, kT);
  const Signal back = filter_causal(P, apply_stable_inverse(inv, theta));
  EXPECT_LT((back.samples() - theta.samples()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(StableInversion, Seed000PlantWithDelayZeroesOutside) {
  // The ZOH-discretized double mass with Padé delay has zeros at 2.55 ± 2.10j and −2.64. It is
  // a double integrator: the rounding residue of Σζ (ζ ≈ 10^5 θ here) is integrated twice by
  // P, so the reproduction error grows as a ramp after the move; 1e-7 of the signal over
  // 1500 samples (1e-9 holds for the non-integrating plants above).
  const AxisModel axis = dai_double_mass();
  const StableInverse inv = stable_inverse(axis.plant);
  EXPECT_EQ(inv.unstable_modes, 3);
  const Signal theta = bumps(1500, 1, axis.sample_time_s);
  const Signal back = filter_causal(axis.plant, apply_stable_inverse(inv, Signal(theta.samples() * 1e-6, axis.sample_time_s)));
  EXPECT_LT((back.samples() - theta.samples() * 1e-6).cwiseAbs().maxCoeff(), 1e-7 * 1e-6);
}

TEST(StableInversion, RejectsNonSquareAndSingularDecoupling) {
  const auto wide = StateSpace::discrete(Eigen::MatrixXd::Identity(2, 2) * 0.5, Eigen::MatrixXd::Identity(2, 2),
                                         Eigen::MatrixXd::Ones(1, 2), Eigen::MatrixXd::Zero(1, 2), kT);
  EXPECT_TRUE(throws_invalid([&] { stable_inverse(wide); }, "plant", "square"));
  // Both outputs read the same state: CB has rank 1.
  Eigen::Matrix2d C;
  C << 1, 0, 1, 0;
  const auto singular = StateSpace::discrete(Eigen::Matrix2d::Identity() * 0.5, Eigen::Matrix2d::Identity(), C,
                                             Eigen::Matrix2d::Zero(), kT);
  EXPECT_TRUE(throws_invalid([&] { stable_inverse(singular); }, "plant", "singular"));
  EXPECT_TRUE(throws_invalid([&] { apply_stable_inverse(stable_inverse(nmp_siso()), bumps(50, 2, kT)); }, "signal", "channels"));
}

}  // namespace
}  // namespace fftune
