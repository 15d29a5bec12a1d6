#include "core/ff/least_squares.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "core/ff/basis.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> names(int p) {
  std::vector<std::string> n;
  for (int j = 0; j < p; ++j) n.push_back("c" + std::to_string(j));
  return n;
}

// A random matrix with orthonormal columns (N × p), from the QR of seeded normal samples.
Eigen::MatrixXd orthonormal_columns(Eigen::Index N, Eigen::Index p, std::uint64_t seed) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(seeded_normal(N, p, seed));
  return qr.householderQ() * Eigen::MatrixXd::Identity(N, p);
}

TEST(LeastSquaresTest, RecoversTheExactSolutionOfAConsistentOverdeterminedSystem) {
  const Eigen::MatrixXd A = seeded_normal(50, 4, 1);
  const Eigen::Vector4d x(1.5, -2.0, 0.25, 1e3);
  const LeastSquaresFit fit = least_squares(A, A * x, names(4), "A");
  EXPECT_LT(testing::max_relative_error(fit.coefficients, x), 1e-12);
  EXPECT_LT(fit.residual.cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(fit.residual_rms, 1e-11);
  EXPECT_NEAR(fit.target_rms, (A * x).norm() / std::sqrt(50.0), 1e-12 * fit.target_rms);
  EXPECT_LT(fit.standard_errors.cwiseAbs().maxCoeff(), 1e-10);  // no noise, σ̂ ≈ 0
}

TEST(LeastSquaresTest, AgreesWithTheSvdSolutionOnAWellConditionedRandomProblem) {
  const Eigen::MatrixXd A = seeded_normal(200, 6, 2);
  const Eigen::VectorXd b = seeded_normal(200, 1, 3);
  const LeastSquaresFit fit = least_squares(A, b, names(6), "A");
  const Eigen::VectorXd svd = A.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
  const Eigen::VectorXd normal = (A.transpose() * A).llt().solve(A.transpose() * b);
  EXPECT_LT(testing::max_relative_error(fit.coefficients, svd), 1e-10);
  EXPECT_LT(testing::max_relative_error(fit.coefficients, normal), 1e-10);
  EXPECT_LT((fit.residual - (b - A * svd)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(fit.residual_rms, (b - A * svd).norm() / std::sqrt(200.0), 1e-12);
  // The residual is orthogonal to the columns (the normal equations hold).
  EXPECT_LT((A.transpose() * fit.residual).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(LeastSquaresTest, StandardErrorsOfASimpleLinearRegressionMatchTheClosedForm) {
  // y = β0 + β1 x + ε: β1 = Sxy/Sxx, β0 = ȳ − β1 x̄, se(β1) = σ̂/√Sxx,
  // se(β0) = σ̂ √(1/N + x̄²/Sxx), σ̂² = RSS/(N − 2).
  const int N = 80;
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(N, 2.0, 10.0);
  const Eigen::VectorXd y = (3.0 + 0.7 * x.array()).matrix() + 0.3 * seeded_normal(N, 1, 4);
  Eigen::MatrixXd A(N, 2);
  A << Eigen::VectorXd::Ones(N), x;
  const LeastSquaresFit fit = least_squares(A, y, {"intercept", "slope"}, "A");

  const double xm = x.mean(), ym = y.mean();
  const double Sxx = (x.array() - xm).square().sum();
  const double Sxy = ((x.array() - xm) * (y.array() - ym)).sum();
  const double beta1 = Sxy / Sxx, beta0 = ym - beta1 * xm;
  const double rss = (y.array() - beta0 - beta1 * x.array()).square().sum();
  const double sigma = std::sqrt(rss / (N - 2));
  EXPECT_NEAR(fit.coefficients(0), beta0, 1e-10);
  EXPECT_NEAR(fit.coefficients(1), beta1, 1e-10);
  EXPECT_NEAR(fit.standard_errors(1), sigma / std::sqrt(Sxx), 1e-10 * sigma);
  EXPECT_NEAR(fit.standard_errors(0), sigma * std::sqrt(1.0 / N + xm * xm / Sxx), 1e-10 * sigma);
  EXPECT_NEAR(fit.residual_rms, std::sqrt(rss / N), 1e-12);
  // Sanity of the noise model: the estimates are within 4 σ of the truth.
  EXPECT_NEAR(fit.coefficients(0), 3.0, 4 * fit.standard_errors(0));
  EXPECT_NEAR(fit.coefficients(1), 0.7, 4 * fit.standard_errors(1));
}

TEST(LeastSquaresTest, StandardErrorsAreInfiniteWhenThereAreNoDegreesOfFreedomLeft) {
  const Eigen::MatrixXd A = seeded_normal(3, 3, 5);
  const LeastSquaresFit fit = least_squares(A, seeded_normal(3, 1, 6), names(3), "A");
  EXPECT_LT(fit.residual.norm(), 1e-12);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(std::isinf(fit.standard_errors(j)));
}

TEST(LeastSquaresTest, ConditionNumbersAreThoseOfTheRawAndColumnScaledRegressor) {
  // A = U Σ Vᵀ with known singular values 1e4 … 1, then columns scaled by 1, 1e3, 1e-3, 1e6:
  // raw and scaled condition numbers against JacobiSVD, and against the construction.
  const Eigen::MatrixXd U = orthonormal_columns(100, 4, 7);
  const Eigen::MatrixXd V = orthonormal_columns(4, 4, 8);
  const Eigen::Vector4d sigma(1e4, 30.0, 5.0, 1.0);
  const Eigen::MatrixXd A0 = U * sigma.asDiagonal() * V.transpose();
  const LeastSquaresFit fit0 = least_squares(A0, seeded_normal(100, 1, 9), names(4), "A");
  EXPECT_NEAR(fit0.raw_condition_number, 1e4, 1e-8 * 1e4);

  const Eigen::MatrixXd A = A0 * Eigen::Vector4d(1.0, 1e3, 1e-3, 1e6).asDiagonal();
  const LeastSquaresFit fit = least_squares(A, seeded_normal(100, 1, 9), names(4), "A");
  const Eigen::VectorXd s = A.jacobiSvd().singularValues();
  EXPECT_NEAR(fit.raw_condition_number, s(0) / s(3), 1e-8 * s(0) / s(3));
  Eigen::MatrixXd As = A;
  for (int j = 0; j < 4; ++j) As.col(j).normalize();
  const Eigen::VectorXd ss = As.jacobiSvd().singularValues();
  EXPECT_NEAR(fit.condition_number, ss(0) / ss(3), 1e-8 * ss(0) / ss(3));
  // The eigenvalues of AₛᵀAₛ, an independent route (well conditioned, so squaring is harmless).
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(As.transpose() * As).eigenvalues();
  EXPECT_NEAR(fit.condition_number, std::sqrt(lambda(3) / lambda(0)), 1e-6 * fit.condition_number);
  // Scaling the columns does not change the scaled condition number.
  EXPECT_NEAR(fit.condition_number, fit0.condition_number, 1e-8 * fit.condition_number);
  EXPECT_GT(fit.raw_condition_number, 1e6 * fit.condition_number);
  // ... nor the fit's predictions.
  const LeastSquaresFit again = least_squares(A, A0 * Eigen::Vector4d(1, 2, 3, 4), names(4), "A");
  EXPECT_LT(testing::max_relative_error(again.coefficients, Eigen::Vector4d(1.0, 2e-3, 3e3, 4e-6)), 1e-9);
}

TEST(LeastSquaresTest, RejectsAColumnThatIsTwiceAnotherAndNamesOneOfThePair) {
  Eigen::MatrixXd A = seeded_normal(40, 3, 10);
  A.col(2) = 2.0 * A.col(0);
  try {
    least_squares(A, seeded_normal(40, 1, 11), {"mass", "damping", "double_mass"}, "reference");
    FAIL() << "did not throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "reference");
    const std::string m = e.what();
    EXPECT_NE(m.find("rank deficient"), std::string::npos) << m;
    EXPECT_TRUE(m.find("'mass'") != std::string::npos || m.find("'double_mass'") != std::string::npos) << m;
    EXPECT_EQ(m.find("'damping'"), std::string::npos) << m;  // the independent column is not blamed
  }
}

TEST(LeastSquaresTest, RejectsADuplicatedAccelerationColumnOfARealBasis) {
  const Reference r = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, 2e-4).reference;
  Eigen::MatrixXd Phi(r.length(), 4);
  Phi.leftCols(3) = basis_regressor(r, BasisSpec{}, 0);
  Phi.col(3) = 3.0 * Phi.col(0);
  try {
    least_squares(Phi, r.acceleration.channel(0), {"acceleration", "jerk", "snap", "acceleration (again)"}, "basis");
    FAIL() << "did not throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "basis");
    const std::string m = e.what();
    EXPECT_NE(m.find("numerical rank 3 of 4"), std::string::npos) << m;
    EXPECT_TRUE(m.find("'acceleration'") != std::string::npos || m.find("'acceleration (again)'") != std::string::npos) << m;
    EXPECT_EQ(m.find("'jerk'"), std::string::npos) << m;
    EXPECT_EQ(m.find("'snap'"), std::string::npos) << m;
  }
  // Without the copy the same data is well posed (seed 000's basis has scaled condition ≈ 1.2).
  const LeastSquaresFit fit = least_squares(Phi.leftCols(3), 25.0 * r.acceleration.channel(0), {"acceleration", "jerk", "snap"}, "basis");
  EXPECT_NEAR(fit.coefficients(0), 25.0, 1e-9);
  EXPECT_LT(fit.condition_number, 2.0);
}

TEST(LeastSquaresTest, RejectsAZeroColumnByName) {
  Eigen::MatrixXd A = seeded_normal(20, 2, 12);
  A.col(1).setZero();
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(A, seeded_normal(20, 1, 13), {"acceleration", "snap"}, "reference"); },
                                      "reference", "'snap' is identically zero"));
}

TEST(LeastSquaresTest, RejectsTooFewSamplesNonFiniteEntriesAndSizeMismatchNamingTheField) {
  const Eigen::MatrixXd A = seeded_normal(10, 3, 14);
  const Eigen::VectorXd b = seeded_normal(10, 1, 15);
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(A.topRows(2), b.head(2), names(3), "reference"); }, "reference",
                                      "more parameters (3) than samples (2)"));
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(A, b.head(9), names(3), "reference"); }, "target", "length 9"));
  Eigen::MatrixXd An = A;
  An(4, 1) = kNaN;
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(An, b, names(3), "reference"); }, "reference", "not finite"));
  Eigen::VectorXd bn = b;
  bn(7) = kInf;
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(A, bn, names(3), "reference"); }, "target", "[7]"));
  EXPECT_TRUE(testing::throws_invalid([&] { least_squares(Eigen::MatrixXd(10, 0), b, {}, "reference"); }, "reference"));
}

TEST(LeastSquaresTest, InstrumentalVariableWithTheRegressorAsInstrumentIsLeastSquares) {
  const Eigen::MatrixXd Phi = seeded_normal(300, 3, 16) * Eigen::Vector3d(1.0, 1e-2, 1e4).asDiagonal();
  const Eigen::VectorXd b = Phi * Eigen::Vector3d(2.0, -1.0, 0.5) + 0.1 * seeded_normal(300, 1, 17);
  const LeastSquaresFit ls = least_squares(Phi, b, names(3), "phi");
  const LeastSquaresFit iv = instrumental_variable(Phi, Phi, b, names(3), "phi");
  EXPECT_LT(testing::max_relative_error(iv.coefficients, ls.coefficients), 1e-10);
  // With Z = Φ the asymptotic covariance σ̂²(ZᵀΦ)⁻¹ZᵀZ(ΦᵀZ)⁻¹ collapses to σ̂²(ΦᵀΦ)⁻¹.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(iv.standard_errors(j), ls.standard_errors(j), 1e-8 * ls.standard_errors(j)) << j;
  EXPECT_NEAR(iv.residual_rms, ls.residual_rms, 1e-12);
  EXPECT_NEAR(iv.target_rms, ls.target_rms, 1e-12);
  // Its condition number is that of the scaled ΦᵀΦ: the square of the regressor's.
  EXPECT_NEAR(iv.condition_number, ls.condition_number * ls.condition_number, 1e-6 * iv.condition_number);
}

TEST(LeastSquaresTest, InstrumentalVariableIsUnbiasedWhereLeastSquaresIsBiasedByNoisyRegressors) {
  // Errors in variables: b = Φ₀ θ + e, but only Φ = Φ₀ + W is measured (σ_w² = 0.5 against a
  // unit-variance Φ₀). Least squares attenuates θ towards θ / (1 + σ_w²) = θ · 2/3; the
  // instruments Z = Φ₀ are correlated with Φ and not with W, so IV is consistent
  // (Söderström & Stoica; seed 001 eq. 16–17).
  const Eigen::Vector2d theta(2.0, -1.0);
  const int runs = 40, N = 400;
  Eigen::Vector2d ls_mean = Eigen::Vector2d::Zero(), iv_mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d iv_var = Eigen::Vector2d::Zero();
  for (int s = 0; s < runs; ++s) {
    const std::uint64_t seed = 1000 + 10 * static_cast<std::uint64_t>(s);
    const Eigen::MatrixXd Phi0 = seeded_normal(N, 2, seed);
    const Eigen::MatrixXd Phi = Phi0 + std::sqrt(0.5) * seeded_normal(N, 2, seed + 1);
    const Eigen::VectorXd b = Phi0 * theta + 0.1 * seeded_normal(N, 1, seed + 2);
    const Eigen::Vector2d ls = least_squares(Phi, b, {"x1", "x2"}, "phi").coefficients;
    const Eigen::Vector2d iv = instrumental_variable(Phi0, Phi, b, {"x1", "x2"}, "phi").coefficients;
    ls_mean += ls / runs;
    iv_mean += iv / runs;
    iv_var += iv.cwiseAbs2() / runs;
  }
  iv_var -= iv_mean.cwiseAbs2();
  const Eigen::Vector2d iv_se_of_mean = (iv_var / runs).cwiseSqrt();
  for (int j = 0; j < 2; ++j) {
    // IV: within 4 standard errors of the mean (and within 2 %).
    EXPECT_NEAR(iv_mean(j), theta(j), 4 * iv_se_of_mean(j)) << j;
    EXPECT_NEAR(iv_mean(j), theta(j), 0.02 * std::abs(theta(j))) << j;
    // LS: attenuated to ≈ 2/3 of the truth, far outside the IV's spread.
    EXPECT_NEAR(ls_mean(j) / theta(j), 2.0 / 3.0, 0.05) << j;
  }
}

TEST(LeastSquaresTest, InstrumentalVariableRejectsUncorrelatedInstrumentsAndBadShapes) {
  const Eigen::MatrixXd Phi = seeded_normal(50, 2, 20);
  const Eigen::VectorXd b = seeded_normal(50, 1, 21);
  Eigen::MatrixXd Z = Phi;
  // An instrument orthogonal to both regressor columns makes ZᵀΦ singular.
  Z.col(1) = seeded_normal(50, 1, 22);
  Eigen::MatrixXd P2 = Phi.leftCols(2);
  Z.col(1) -= P2 * (P2.transpose() * P2).ldlt().solve(P2.transpose() * Z.col(1));
  try {
    instrumental_variable(Z, Phi, b, {"acceleration", "snap"}, "instruments");
    FAIL() << "did not throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.field(), "instruments");
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(testing::throws_invalid([&] { instrumental_variable(Phi.topRows(40), Phi, b, {"a", "b"}, "phi"); }, "phi", "shape"));
  EXPECT_TRUE(testing::throws_invalid([&] { instrumental_variable(Phi, Phi, b.head(10), {"a", "b"}, "phi"); }, "target"));
  EXPECT_TRUE(testing::throws_invalid([&] { instrumental_variable(Phi.topRows(1), Phi.topRows(1), b.head(1), {"a", "b"}, "phi"); },
                                      "phi", "more parameters"));
  Eigen::MatrixXd Zn = Phi;
  Zn(3, 0) = kNaN;
  EXPECT_TRUE(testing::throws_invalid([&] { instrumental_variable(Zn, Phi, b, {"a", "b"}, "phi"); }, "phi", "not finite"));
}

}  // namespace
}  // namespace fftune
