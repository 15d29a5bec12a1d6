#include "core/inversion/approximate_inverse.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/lti/polynomial.h"
#include "core/signal/filter.h"
#include "core/stage/virtual_stage.h"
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

}  // namespace
}  // namespace fftune
