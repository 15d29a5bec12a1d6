#include "core/lti/transmission_zeros.h"

#include <gtest/gtest.h>

#include "core/lti/conversions.h"
#include "core/lti/interconnect.h"
#include "core/presets/design_helpers.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::same_roots;

TEST(TransmissionZeros, SisoEqualsNumeratorRoots) {
  Eigen::VectorXcd z(3), p(4);
  z << 2.0, std::complex<double>(0.5, 0.6), std::complex<double>(0.5, -0.6);
  p << 0.9, 0.8, std::complex<double>(0.1, 0.2), std::complex<double>(0.1, -0.2);
  const StateSpace G = to_state_space(Zpk(z, p, 1.3, TimeBase::discrete(1e-3)));
  EXPECT_TRUE(same_roots(transmission_zeros(G), z, 1e-9));
}

// Seed 003 eq. 32 as printed: zeros 0.9967, roots of z² − 2z + 0.9996 (1.02 and 0.98, the
// paper's rounding puts one outside the circle), z² − 1.7z + 0.9532, and the NMP pair
// z² − 2.03z + 5.045 with |z| = √5.045 = 2.246.
TEST(TransmissionZeros, Seed003Eq32PrintedZerosIncludeTheOutsidePair) {
  using namespace preset_design;
  const Eigen::VectorXcd zeros = roots({real_root(0.9967), quadratic_roots(-2.0, 0.9996), quadratic_roots(-1.7, 0.9532),
                                        quadratic_roots(-2.03, 5.045)});
  const Eigen::VectorXcd poles = roots({real_root(0.796), real_root(0.9969), quadratic_roots(-2.0, 0.9995),
                                        quadratic_roots(-1.418, 0.6218), quadratic_roots(-1.544, 0.9635)});
  const StateSpace P = to_state_space(Zpk(zeros, poles, 0.011003, TimeBase::discrete(1e-4)));
  const Eigen::VectorXcd found = transmission_zeros(P);
  EXPECT_TRUE(same_roots(found, zeros, 1e-7));
  int outside_pair = 0;
  for (Eigen::Index i = 0; i < found.size(); ++i) {
    if (std::abs(found(i).imag()) > 1.0) {
      EXPECT_NEAR(std::abs(found(i)), std::sqrt(5.045), 1e-9);
      ++outside_pair;
    }
  }
  EXPECT_EQ(outside_pair, 2);
  // And the printed pole pair z² − 2z + 0.9995 has a root at 1 + √0.0005 = 1.0224 outside the circle.
  EXPECT_NEAR(quadratic_roots(-2.0, 0.9995)(0).real(), 1.0 + std::sqrt(0.0005), 1e-12);
}

TEST(TransmissionZeros, MimoZerosInvariantUnderInputOutputTransformations) {
  // diag(G1, G2) with known zeros, mixed by constant invertible matrices: the zeros are the union.
  const TimeBase tb = TimeBase::discrete(1e-3);
  Eigen::VectorXcd z1(1), p1(2), z2(1), p2(2);
  z1 << 1.8;  // non-minimum phase
  p1 << 0.5, 0.7;
  z2 << -0.3;
  p2 << std::complex<double>(0.6, 0.3), std::complex<double>(0.6, -0.3);
  const StateSpace G = append({to_state_space(Zpk(z1, p1, 1.0, tb)), to_state_space(Zpk(z2, p2, 2.0, tb))});
  Eigen::Matrix2d L, R;
  L << 1.0, 0.4, -0.3, 1.0;
  R << 0.7, 0.2, 0.5, 1.1;
  const StateSpace mixed = series(series(StateSpace::gain(R, tb), G), StateSpace::gain(L, tb));
  const Eigen::VectorXcd expected = (Eigen::VectorXcd(2) << 1.8, -0.3).finished();
  EXPECT_TRUE(same_roots(transmission_zeros(mixed), expected, 1e-9));
}

// Every root of `kept` has its conjugate in `kept` (as many times).
bool conjugate_closed(const Eigen::VectorXcd& kept) {
  for (Eigen::Index i = 0; i < kept.size(); ++i) {
    Eigen::Index same = 0, conj = 0;
    for (Eigen::Index j = 0; j < kept.size(); ++j) {
      same += kept(j) == kept(i);
      conj += kept(j) == std::conj(kept(i));
    }
    if (same != conj) return false;
  }
  return true;
}

std::complex<double> polar(double r, double angle) { return std::polar(r, angle); }

TEST(SmallestConjugateClosed, KeepsTheSmallestWhenThePairsFit) {
  Eigen::VectorXcd z(5);
  z << 3e6, std::complex<double>(0.5, 0.6), -0.5, std::complex<double>(0.5, -0.6), 2e6;
  Eigen::VectorXcd expected(3);
  expected << -0.5, std::complex<double>(0.5, 0.6), std::complex<double>(0.5, -0.6);
  EXPECT_TRUE(same_roots(smallest_conjugate_closed(z, 3), expected, 0.0));
}

// The pair at |z| ≈ 1.00e5 no longer fits in one remaining place: it is passed over for the next
// real root. Cutting the magnitude-sorted list would keep one half of the pair.
TEST(SmallestConjugateClosed, PassesOverAPairThatStraddlesTheCount) {
  Eigen::VectorXcd z(4);
  z << -0.5, std::complex<double>(1e5, 1e3), std::complex<double>(1e5, -1e3), 2e5;
  const Eigen::VectorXcd kept = smallest_conjugate_closed(z, 2);
  Eigen::VectorXcd expected(2);
  expected << -0.5, 2e5;
  EXPECT_TRUE(same_roots(kept, expected, 0.0));
}

// Spurious zeros on a ring (the numerical images of a multiple infinite zero): two pairs of one
// magnitude, listed interleaved. A magnitude sort may order them p, conj q, conj p, q; any cut
// inside must still take pairs whole.
TEST(SmallestConjugateClosed, EqualMagnitudePairsOnARingAreTakenWhole) {
  const double R = 4.2e4;
  Eigen::VectorXcd z(6);
  z << polar(R, 0.7), std::conj(polar(R, 2.1)), -0.25, std::conj(polar(R, 0.7)), polar(R, 2.1), -R;
  for (Eigen::Index count = 0; count <= 6; ++count) {
    SCOPED_TRACE(count);
    const Eigen::VectorXcd kept = smallest_conjugate_closed(z, count);
    ASSERT_EQ(kept.size(), count);
    EXPECT_TRUE(conjugate_closed(kept));
    if (count >= 1) {
      EXPECT_TRUE((kept.array() == std::complex<double>(-0.25, 0.0)).any());
    }
  }
}

TEST(SmallestConjugateClosed, AnOddCountWithOnlyPairsLeftIsANumericalFailure) {
  Eigen::VectorXcd z(4);
  z << std::complex<double>(0.5, 0.6), std::complex<double>(0.5, -0.6), std::complex<double>(9, 1),
      std::complex<double>(9, -1);
  EXPECT_THROW(smallest_conjugate_closed(z, 3), NumericalFailure);
  EXPECT_THROW(smallest_conjugate_closed(z, 5), InvalidArgument);
  EXPECT_THROW(smallest_conjugate_closed(z, -1), InvalidArgument);
}

TEST(SmallestConjugateClosed, ASetNotClosedUnderConjugationIsRefused) {
  Eigen::VectorXcd z(2);
  z << std::complex<double>(0.5, 0.6), std::complex<double>(0.3, -0.6);
  EXPECT_THROW(smallest_conjugate_closed(z, 2), InvalidArgument);
  // Keeping none needs no pairing: a one-state system of subnormal gain had QZ return two such
  // values where it has no finite zero (fuzz/regressions/model_json/tf_subnormal_gain_…).
  EXPECT_EQ(smallest_conjugate_closed(z, 0).size(), 0);
}

// A PD realized with A = 0 (one state, the delayed input): its zero 0.95 was lost when B and C
// were scaled to the size of A and bs·cs·D underflowed to 0.
TEST(TransmissionZeros, ZeroOfAStaticStateRealizationIsFound) {
  const auto pd = TransferFunction::discrete(Eigen::Vector2d(40000, -38000), Eigen::Vector2d(1, 0), 1e-3);
  const StateSpace G = to_state_space(pd);
  ASSERT_EQ(G.A().norm(), 0.0);
  EXPECT_TRUE(same_roots(transmission_zeros(G), Eigen::VectorXcd::Constant(1, 0.95), 1e-12));
  const Zpk z = to_zpk(G);
  EXPECT_TRUE(same_roots(z.zeros(), Eigen::VectorXcd::Constant(1, 0.95), 1e-12));
  EXPECT_NEAR(z.gain(), 40000.0, 1e-9);
}

TEST(TransmissionZeros, NonSquareIsRejected) {
  const auto G = StateSpace::discrete(Eigen::MatrixXd::Identity(2, 2) * 0.5, Eigen::MatrixXd::Ones(2, 1),
                                      Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1), 1e-3);
  EXPECT_TRUE(testing::throws_invalid([&] { transmission_zeros(G); }, "system", "square"));
}

}  // namespace
}  // namespace fftune
