#include "core/inversion/approximate_inverse.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"
#include "tests/core/plant_family/plant_family.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

const double kT = 1e-3;

Zpk nmp_plant() {
  Eigen::VectorXcd z(3), p(4);
  z << 1.7, std::complex<double>(-1.1, 0.4), std::complex<double>(-1.1, -0.4);  // three uncancellable zeros
  p << 0.95, 0.6, std::complex<double>(0.7, 0.25), std::complex<double>(0.7, -0.25);
  return Zpk(z, p, 0.02, TimeBase::discrete(kT));
}

Eigen::VectorXd grid() { return Eigen::VectorXd::LinSpaced(60, 0.5, 499.0); }

Eigen::VectorXcd product_response(const PreviewFilter& F, const Zpk& P) {
  return F.frequency_response(grid()).cwiseProduct(P.frequency_response(grid()));
}

TEST(ApproximateInverse, ZpetcHasZeroPhaseErrorAndUnitDcGain) {
  const Zpk P = nmp_plant();
  const PreviewFilter F = zpetc(P);
  EXPECT_TRUE(F.is_stable());
  const Eigen::VectorXcd FP = product_response(F, P);
  EXPECT_LT(FP.imag().cwiseAbs().maxCoeff(), 1e-10 * FP.cwiseAbs().maxCoeff());
  EXPECT_NEAR(F.frequency_response(Eigen::VectorXd::Zero(1))(0).real() * P.dc_gain(), 1.0, 1e-12);
}

TEST(ApproximateInverse, ZmetcHasUnitMagnitudeEverywhere) {
  const Zpk P = nmp_plant();
  const Eigen::VectorXcd FP = product_response(zmetc(P), P);
  EXPECT_LT((FP.cwiseAbs().array() - 1.0).abs().maxCoeff(), 1e-10);
}

TEST(ApproximateInverse, NmpzitcLeavesExactlyTheUnstableZeroFactor) {
  const Zpk P = nmp_plant();
  const ZeroFactorization f = factorize_zeros(P);
  ASSERT_EQ(f.unstable_zeros.size(), 3);
  ASSERT_EQ(f.stable_zeros.size(), 0);
  const Eigen::VectorXcd FP = product_response(nmpzitc(P), P);
  const Eigen::VectorXd bu = poly_from_roots(f.unstable_zeros);
  const double bu1 = poly_evaluate(bu, 1.0).real();
  const Eigen::VectorXd g = grid();
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    const std::complex<double> expected = poly_evaluate(bu, TimeBase::discrete(kT).frequency_point(g(i))) / bu1;
    EXPECT_LT(std::abs(FP(i) - expected), 1e-10 * std::abs(expected));
  }
}

TEST(ApproximateInverse, AllThreeAreExactForMinimumPhasePlant) {
  Eigen::VectorXcd z(1), p(3);
  z << 0.5;
  p << 0.9, 0.8, 0.1;
  const Zpk P(z, p, 0.3, TimeBase::discrete(kT));
  for (const PreviewFilter& F : {zpetc(P), zmetc(P), nmpzitc(P)}) {
    EXPECT_EQ(F.preview_steps(), 2);
    EXPECT_LT((product_response(F, P).array() - 1.0).abs().maxCoeff(), 1e-12);
  }
}

TEST(ApproximateInverse, ZpetcInTimeDomainEqualsSymmetricFirOfUnstableZeros) {
  // P · ZPETC = B_u(z) B_u(z^{-1}) / B_u(1)²: a symmetric FIR, computed here independently.
  const Zpk P = nmp_plant();
  const ZeroFactorization f = factorize_zeros(P);
  const Eigen::VectorXd bu = poly_from_roots(f.unstable_zeros);
  const double bu1 = poly_evaluate(bu, 1.0).real();
  const Eigen::VectorXd taps = poly_multiply(bu, bu.reverse()) / (bu1 * bu1);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(800, 1);
  r.middleRows(200, 400) = seeded_normal(400, 1, 3);
  const Signal ref(r, kT);
  const Signal u = zpetc(P).apply(ref);
  const Signal y = filter_causal(to_state_space(P), u);
  const Signal expected = filter_fir_centered(taps, ref, FirEdge::kZero);
  EXPECT_LT((y.samples() - expected.samples()).middleRows(50, 700).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ApproximateInverse, RejectsContinuousAndZeroGainPlants) {
  EXPECT_TRUE(testing::throws_invalid(
      [] { zpetc(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd::Constant(1, -1.0), 1.0, TimeBase::continuous())); }, "plant",
      "discrete"));
  EXPECT_TRUE(testing::throws_invalid(
      [] { zpetc(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd::Constant(1, 0.5), 0.0, TimeBase::discrete(kT))); }, "plant",
      "zero gain"));
}


// ---------------------------------------------------------------------------------------------
// The same inverses from a state space (issue 18): no factored form on the compute path.

/// max over the grid of |F(e^{jω}) P(e^{jω}) − target(e^{jω})| / |target|, P evaluated by its own
/// state space (a dense LU per frequency, independent of how F was built).
template <typename Target>
double worst_relative_error(const PreviewFilter& F, const StateSpace& P, Target target, const Eigen::VectorXd& f) {
  const Eigen::VectorXcd Fr = F.frequency_response(f);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> z = P.time_base().frequency_point(f(i));
    const std::complex<double> t = target(z);
    worst = std::max(worst, std::abs(Fr(i) * P.evaluate(z)(0, 0) - t) / std::abs(t));
  }
  return worst;
}

TEST(ApproximateInverseStateSpace, EqualTheZpkVersionsWhereThoseExist) {
  const Zpk Pz = nmp_plant();
  const StateSpace P = to_state_space(Pz);
  const std::vector<std::pair<PreviewFilter, PreviewFilter>> pairs{{nmpzitc(P), nmpzitc(Pz)}, {zpetc(P), zpetc(Pz)}, {zmetc(P), zmetc(Pz)}};
  for (const auto& [ss, zpk] : pairs) {
    EXPECT_EQ(ss.preview_steps(), zpk.preview_steps());
    const Eigen::VectorXcd a = ss.frequency_response(grid()), b = zpk.frequency_response(grid());
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9 * b.cwiseAbs().maxCoeff());
    EXPECT_TRUE(ss.is_stable());
  }
  const CancellableInverse inv = cancellable_inverse(P);
  EXPECT_EQ(inv.relative_degree, 1);
  EXPECT_EQ(inv.cancelled_zeros, 0);
  EXPECT_TRUE(testing::same_roots(inv.uncancelled_zeros, Pz.zeros(), 1e-10));
  EXPECT_NEAR(inv.plant_gain, 0.02, 1e-15);
  EXPECT_LT(inv.dropped_coupling, 1e-12);
  EXPECT_LT(inv.cayley_hamilton_residual, 1e-12);
}

// A generated loop (tests/core/plant_family: a 550 kg non-collocated double mass at 120 µs, PI +
// double lead + notch by Tustin, typed as tf coefficients) whose T_c has no factored form that
// reproduces it to 1e-6 — the failure — still has every inverse, exact to 1e-8 on the
// unit circle against the state space of T_c itself.
TEST(ApproximateInverseStateSpace, InvertAT_cWhoseFactoredFormFailsItsCheck) {
  const testing::GeneratedLoop loop = testing::build_loop(testing::draw_loop(93));
  ASSERT_TRUE(loop.kept);
  const StateSpace tc = loop_systems(loop.plant, loop.feedback).complementary;
  const FactoredForm shown = factored_form(tc);
  ASSERT_FALSE(shown.verified) << "the premise: T_c's zpk form is not reproducible (relative error " << shown.relative_error << ")";
  EXPECT_GT(shown.relative_error, 1e-6);
  const CancellableInverse inv = cancellable_inverse(tc);
  ASSERT_GT(inv.uncancelled_zeros.size(), 0);
  const Eigen::VectorXcd zu = inv.uncancelled_zeros;
  const auto bu = [&](std::complex<double> z) {
    std::complex<double> v = 1.0;
    for (Eigen::Index i = 0; i < zu.size(); ++i) v *= z - zu(i);
    return v;
  };
  const double bu1 = inv.uncancelled_at_one();
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(200, 1.0, 0.49 / loop.spec.sample_time_s);
  // NMPZITC: F T_c = B_u(z)/B_u(1);  ZPETC: B_u(z) B_u(1/z)/B_u(1)².
  EXPECT_LT(worst_relative_error(nmpzitc(tc), tc, [&](std::complex<double> z) { return bu(z) / bu1; }, f), 1e-8);
  EXPECT_LT(worst_relative_error(zpetc(tc), tc, [&](std::complex<double> z) { return bu(z) * bu(1.0 / z) / (bu1 * bu1); }, f), 1e-8);
  EXPECT_LT(nmpzitc(tc).factored_form_error(), std::numeric_limits<double>::infinity());  // a display form exists
}

// Tustin gives a controller of relative degree k exactly k zeros at z = −1 (here an integrator and
// a 2nd-order low-pass: three). Computed as eigenvalues they scatter on a ring of radius ~1e-5 —
// some inside the circle, where NMPZITC of a factored form used to cancel them into poles that
// ring at the Nyquist frequency. They stay uncancelled, exactly at −1.
TEST(ApproximateInverseStateSpace, ATustinControllersZerosAtMinusOneStayUncancelledExactly) {
  const double T = 1e-4, wc = 2 * M_PI * 40.0, wl = 2 * M_PI * 400.0;
  const StateSpace K = discretize_tustin(
      to_state_space(TransferFunction::continuous(Eigen::VectorXd::Constant(1, wc * wl * wl), Eigen::Vector4d(1, 2 * 0.7 * wl, wl * wl, 0))), T);
  const StateSpace P = discretize_zoh(to_state_space(TransferFunction::continuous(Eigen::VectorXd::Ones(1), Eigen::Vector3d(1e-3, 0.05, 1.0))), T);
  const StateSpace tc = loop_systems(P, to_state_space(to_transfer_function(K))).complementary;
  const CancellableInverse inv = cancellable_inverse(tc);
  for (Eigen::Index i = 0; i < inv.uncancelled_zeros.size(); ++i) EXPECT_EQ(inv.uncancelled_zeros(i), -1.0);
  EXPECT_EQ(inv.uncancelled_zeros.size(), 3);
  EXPECT_LT(inv.dropped_coupling, 1e-14);
  EXPECT_LT(inv.cayley_hamilton_residual, 1e-14);
  // Everything else is cancelled (the plant's sampling zero at −0.9983 too): F T_c = ((z + 1)/2)³,
  // to 1e-6 — the controller passed through its transfer-function coefficients, which put the
  // triple zero at −1 only to ~1e-4 (eigenvalues −1.00009 ± 1.5e-4j, −0.99982): G_c keeps the
  // model's own χ_u(z)/χ_u(1), within 2e-7 of ((z + 1)/2)³ at 1 Hz and 1e-8 near Nyquist.
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(100, 1.0, 4900.0);
  EXPECT_LT(worst_relative_error(nmpzitc(tc), tc, [&](std::complex<double> z) { return std::pow((z + 1.0) / 2.0, 3); }, f), 1e-6);
}

TEST(ApproximateInverseStateSpace, AZeroAtZEqualsOneHasNoInverseAndZmetcRefusesZerosOnTheCircle) {
  const TimeBase tb = TimeBase::discrete(kT);
  Eigen::VectorXcd p(2);
  p << 0.5, 0.3;
  const StateSpace washout = to_state_space(Zpk(Eigen::VectorXcd::Constant(1, 1.0), p, 1.0, tb));
  EXPECT_TRUE(testing::throws_invalid([&] { nmpzitc(washout); }, "plant", "zero on the unit circle at 0 Hz (z = 1): its inverse does not exist"));
  EXPECT_TRUE(testing::throws_invalid([&] { zpetc(washout); }, "plant", "0 Hz"));
  const StateSpace nyquist_zero = to_state_space(Zpk(Eigen::VectorXcd::Constant(1, -1.0), p, 1.0, tb));
  EXPECT_TRUE(testing::throws_invalid([&] { zmetc(nyquist_zero); }, "plant", "500 Hz): ZMETC would mirror it onto the circle"));
  // NMPZITC leaves it: F P = (z + 1)/2.
  EXPECT_LT(worst_relative_error(nmpzitc(nyquist_zero), nyquist_zero, [](std::complex<double> z) { return (z + 1.0) / 2.0; }, grid()), 1e-12);
  EXPECT_TRUE(testing::throws_invalid([&] { cancellable_inverse(washout, 0.0); }, "radius"));
  const StateSpace lag = StateSpace::continuous(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Ones(1, 1),
                                                Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_TRUE(testing::throws_invalid([&] { cancellable_inverse(lag); }, "plant", "discrete"));
}

// A plant behind an exact delay of 40 samples and with a non-minimum-phase zero: the delay is
// factored off exactly (40 poles at 0 would scatter to a ring of radius 0.4 as eigenvalues),
// and the preview is 40 + r + n_u.
TEST(ApproximateInverseStateSpace, FactorAnExactDelayOff) {
  const TimeBase tb = TimeBase::discrete(kT);
  const StateSpace P = to_state_space(nmp_plant());
  const StateSpace delayed = series(delay_chain(40, 1, tb), P);
  const PreviewFilter F = nmpzitc(delayed), F0 = nmpzitc(P);
  EXPECT_EQ(F.preview_steps(), 40 + 1 + 3);
  EXPECT_EQ(F0.preview_steps(), 1 + 3);
  // The same causal part: F = z^{40} F0, and F·P_delayed = F0·P = B_u(z)/B_u(1).
  EXPECT_EQ(F.realization().states(), F0.realization().states());
  const Eigen::VectorXcd a = F.realization().frequency_response_siso(grid()), b = F0.realization().frequency_response_siso(grid());
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9 * b.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace fftune
