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

TEST(TransmissionZeros, NonSquareIsRejected) {
  const auto G = StateSpace::discrete(Eigen::MatrixXd::Identity(2, 2) * 0.5, Eigen::MatrixXd::Ones(2, 1),
                                      Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1), 1e-3);
  EXPECT_TRUE(testing::throws_invalid([&] { transmission_zeros(G); }, "system", "square"));
}

}  // namespace
}  // namespace fftune
