#include "core/lti/spectral_split.h"

#include <gtest/gtest.h>

#include "core/lti/interconnect.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

TEST(SpectralSplit, SeparatesInsideAndOutsideAndSumsToTheSystem) {
  // Eigenvalues 0.5, 2.0, 0.3 ± 0.4j, 1.2 ± 0.9j in a non-normal, rotated realization.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 6);
  J(0, 0) = 0.5;
  J(1, 1) = 2.0;
  J.block(2, 2, 2, 2) << 0.3, 0.4, -0.4, 0.3;
  J.block(4, 4, 2, 2) << 1.2, 0.9, -0.9, 1.2;
  J(0, 1) = 3.0;  // coupling: non-normal
  J(2, 4) = 1.0;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Random(6, 6) + 3.0 * Eigen::MatrixXd::Identity(6, 6);
  const Eigen::MatrixXd A = Q * J * Q.inverse();
  const auto sys = StateSpace::discrete(A, Eigen::MatrixXd::Random(6, 2), Eigen::MatrixXd::Random(2, 6),
                                        Eigen::MatrixXd::Random(2, 2), 1e-3);
  const ModulusSplit split = split_by_modulus(sys, 1.0);
  EXPECT_EQ(split.inner.states(), 3);
  EXPECT_EQ(split.outer.states(), 3);
  for (Eigen::Index i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(split.inner.poles()(i)), 1.0);
    EXPECT_GT(std::abs(split.outer.poles()(i)), 1.0);
  }
  const StateSpace sum = parallel(split.inner, split.outer);
  for (std::complex<double> z : {std::complex<double>(0.1, 0.99), std::complex<double>(-1.0, 0.0), std::complex<double>(3.0, 1.0)}) {
    EXPECT_LT((sum.evaluate(z) - sys.evaluate(z)).norm(), 1e-9 * sys.evaluate(z).norm());
  }
}

TEST(SpectralSplit, HandlesJordanBlockOfADoubleIntegratorAndUnstablePole) {
  // Double pole at 1 (Jordan block, no eigenvector basis) plus a pole at 1.5.
  Eigen::Matrix3d A;
  A << 1, 1, 0, 0, 1, 0, 0, 0, 1.5;
  const auto sys = StateSpace::discrete(A, Eigen::Vector3d(0, 1, 1), Eigen::RowVector3d(1, 0, 1), Eigen::MatrixXd::Zero(1, 1), 1e-3);
  const ModulusSplit split = split_by_modulus(sys, 1.0);
  EXPECT_EQ(split.inner.states(), 2);  // |λ| = 1 counts as inner
  EXPECT_EQ(split.outer.states(), 1);
  EXPECT_EQ(split.marginal_modes, 2);
  EXPECT_NEAR(split.outer.poles()(0).real(), 1.5, 1e-12);
  const std::complex<double> z(0.3, 0.2);
  EXPECT_LT(std::abs(parallel(split.inner, split.outer).evaluate(z)(0, 0) - sys.evaluate(z)(0, 0)), 1e-12);
}

}  // namespace
}  // namespace fftune
