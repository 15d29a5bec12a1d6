#include "core/lti/polynomial.h"

#include <gtest/gtest.h>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::same_roots;
using testing::throws_invalid;

TEST(Polynomial, MultiplyIsConvolution) {
  // (x + 1)(x − 2) = x² − x − 2
  const Eigen::VectorXd p = poly_multiply(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -2));
  EXPECT_EQ(p, Eigen::Vector3d(1, -1, -2));
}

TEST(Polynomial, AddAlignsAtConstantTerm) {
  EXPECT_EQ(poly_add(Eigen::Vector3d(1, 0, 0), Eigen::Vector2d(2, 3)), Eigen::Vector3d(1, 2, 3));
}

TEST(Polynomial, FromRootsExpandsConjugatePairs) {
  Eigen::VectorXcd r(3);
  r << std::complex<double>(0.5, 0.5), std::complex<double>(0.5, -0.5), 2.0;
  // (x² − x + 0.5)(x − 2) = x³ − 3x² + 2.5x − 1
  const Eigen::VectorXd p = poly_from_roots(r);
  ASSERT_EQ(p.size(), 4);
  EXPECT_NEAR(p(0), 1.0, 1e-15);
  EXPECT_NEAR(p(1), -3.0, 1e-15);
  EXPECT_NEAR(p(2), 2.5, 1e-15);
  EXPECT_NEAR(p(3), -1.0, 1e-15);
}

TEST(Polynomial, FromRootsRejectsUnpairedComplexRoot) {
  Eigen::VectorXcd r(1);
  r << std::complex<double>(0.5, 0.5);
  EXPECT_TRUE(throws_invalid([&] { poly_from_roots(r); }, "roots", "conjugat"));
}

TEST(Polynomial, RootsOfKnownQuadraticAndTrailingZeros) {
  // x²(x² − 2.03x + 5.045): seed 003 eq. 32's NMP pair and a double root at 0.
  Eigen::VectorXd p(5);
  p << 1.0, -2.03, 5.045, 0.0, 0.0;
  Eigen::VectorXcd expected(4);
  const double re = 1.015, im = std::sqrt(5.045 - 1.015 * 1.015);
  expected << std::complex<double>(re, im), std::complex<double>(re, -im), 0.0, 0.0;
  EXPECT_TRUE(same_roots(poly_roots(p), expected, 1e-12));
}

TEST(Polynomial, RootsRejectNonFinite) {
  EXPECT_TRUE(throws_invalid([] { poly_roots(Eigen::Vector2d(1.0, std::nan(""))); }, "coefficients", "not finite"));
}

TEST(Polynomial, EvaluateByHorner) {
  const Eigen::Vector3d p(2, -3, 1);  // 2x² − 3x + 1
  EXPECT_NEAR(std::abs(poly_evaluate(p, 3.0) - 10.0), 0.0, 1e-15);
  const std::complex<double> j(0, 1);
  EXPECT_NEAR(std::abs(poly_evaluate(p, j) - (-2.0 - 3.0 * j + 1.0)), 0.0, 1e-15);
}

TEST(Polynomial, TrimDropsExactLeadingZeros) {
  EXPECT_EQ(poly_trim(Eigen::Vector3d(0, 0, 4)), Eigen::VectorXd::Constant(1, 4));
  EXPECT_EQ(poly_degree(Eigen::Vector3d(0, 1, 4)), 1);
}

}  // namespace
}  // namespace fftune
