#include "core/ff/least_squares.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "core/common/checks.h"

namespace fftune {

namespace {

constexpr double kMaxScaledCondition = 1e12;

double condition(const Eigen::MatrixXd& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() == 0 || s(s.size() - 1) == 0.0) return std::numeric_limits<double>::infinity();
  return s(0) / s(s.size() - 1);
}

}  // namespace

LeastSquaresFit least_squares(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                              const std::vector<std::string>& column_names, const std::string& field) {
  const Eigen::Index N = A.rows();
  const Eigen::Index p = A.cols();
  FFTUNE_CHECK_ARG(static_cast<Eigen::Index>(column_names.size()) == p, field, "internal: column names do not match the regressor");
  FFTUNE_CHECK_ARG(p >= 1, field, "no regressor columns");
  FFTUNE_CHECK_ARG(N >= p, field,
                   "more parameters (" + std::to_string(p) + ") than samples (" + std::to_string(N) + ")");
  FFTUNE_CHECK_ARG(b.size() == N, "target",
                   "length " + std::to_string(b.size()) + " does not match the regressor's " + std::to_string(N) + " samples");
  require_finite(A, field);
  require_finite(b, "target");

  // Scale columns to unit norm; a zero column is rank deficiency by itself.
  Eigen::VectorXd scale(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double n = A.col(j).norm();
    FFTUNE_CHECK_ARG(n > 0.0, field,
                     "basis column '" + column_names[static_cast<std::size_t>(j)] + "' is identically zero on this data");
    scale(j) = 1.0 / n;
  }
  const Eigen::MatrixXd As = A * scale.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(As);
  qr.setThreshold(1.0 / kMaxScaledCondition);
  const Eigen::Index rank = qr.rank();
  const double cond = condition(As);
  if (rank < p || cond > kMaxScaledCondition) {
    // The pivoting puts the columns best explained by the others last.
    std::string names;
    const Eigen::Index first_dependent = rank < p ? rank : p - 1;
    for (Eigen::Index k = first_dependent; k < p; ++k) {
      if (!names.empty()) names += ", ";
      names += "'" + column_names[static_cast<std::size_t>(qr.colsPermutation().indices()(k))] + "'";
    }
    throw InvalidArgument(field, "the regressor is rank deficient (numerical rank " + std::to_string(rank) + " of " +
                                     std::to_string(p) + ", scaled condition number " + std::to_string(cond) +
                                     "): basis column " + names +
                                     " is a linear combination of the others on this data; drop it or use a richer reference");
  }

  LeastSquaresFit fit;
  const Eigen::VectorXd xs = qr.solve(b);
  fit.coefficients = scale.asDiagonal() * xs;
  fit.residual = b - A * fit.coefficients;
  const double rss = fit.residual.squaredNorm();
  fit.residual_rms = std::sqrt(rss / static_cast<double>(N));
  fit.target_rms = std::sqrt(b.squaredNorm() / static_cast<double>(N));
  fit.condition_number = cond;
  fit.raw_condition_number = condition(A);

  // Cov(x̂) = σ̂² (AᵀA)^{-1} = σ̂² S (R^{-1} R^{-T}) S in the unpivoted, unscaled coordinates.
  const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd cov_pivoted = Rinv * Rinv.transpose();
  const auto& perm = qr.colsPermutation().indices();
  const double sigma2 = N > p ? rss / static_cast<double>(N - p) : std::numeric_limits<double>::infinity();
  fit.standard_errors.resize(p);
  for (Eigen::Index k = 0; k < p; ++k) {
    const Eigen::Index j = perm(k);
    fit.standard_errors(j) = std::sqrt(sigma2 * cov_pivoted(k, k)) * scale(j);
  }
  return fit;
}

LeastSquaresFit instrumental_variable(const Eigen::Ref<const Eigen::MatrixXd>& Z, const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                                      const Eigen::Ref<const Eigen::VectorXd>& b, const std::vector<std::string>& column_names,
                                      const std::string& field) {
  const Eigen::Index N = Phi.rows();
  const Eigen::Index p = Phi.cols();
  FFTUNE_CHECK_ARG(static_cast<Eigen::Index>(column_names.size()) == p, field, "internal: column names do not match the regressor");
  FFTUNE_CHECK_ARG(Z.rows() == N && Z.cols() == p, field, "instruments and regressor differ in shape");
  FFTUNE_CHECK_ARG(p >= 1 && N >= p, field, "more parameters (" + std::to_string(p) + ") than samples (" + std::to_string(N) + ")");
  FFTUNE_CHECK_ARG(b.size() == N, "target", "length does not match the regressor");
  require_finite(Z, field);
  require_finite(Phi, field);
  require_finite(b, "target");
  Eigen::VectorXd sz(p), sp(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double nz = Z.col(j).norm(), np = Phi.col(j).norm();
    FFTUNE_CHECK_ARG(nz > 0.0 && np > 0.0, field,
                     "basis column '" + column_names[static_cast<std::size_t>(j)] + "' is identically zero on this data");
    sz(j) = 1.0 / nz;
    sp(j) = 1.0 / np;
  }
  const Eigen::MatrixXd M = sz.asDiagonal() * (Z.transpose() * Phi) * sp.asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  qr.setThreshold(1.0 / kMaxScaledCondition);
  const double cond = condition(M);
  if (qr.rank() < p || cond > kMaxScaledCondition) {
    std::string names;
    for (Eigen::Index k = std::min(qr.rank(), p - 1); k < p; ++k) {
      if (!names.empty()) names += ", ";
      names += "'" + column_names[static_cast<std::size_t>(qr.colsPermutation().indices()(k))] + "'";
    }
    throw InvalidArgument(field, "the instrumental-variable equations are singular (scaled condition number " +
                                     std::to_string(cond) + "): basis column " + names +
                                     " is not excited independently of the others by this reference");
  }
  LeastSquaresFit fit;
  const Eigen::VectorXd rhs = sz.asDiagonal() * (Z.transpose() * b);
  fit.coefficients = sp.asDiagonal() * qr.solve(rhs);
  fit.residual = b - Phi * fit.coefficients;
  const double rss = fit.residual.squaredNorm();
  fit.residual_rms = std::sqrt(rss / static_cast<double>(N));
  fit.target_rms = std::sqrt(b.squaredNorm() / static_cast<double>(N));
  fit.condition_number = cond;
  fit.raw_condition_number = condition(Z.transpose() * Phi);
  const double sigma2 = N > p ? rss / static_cast<double>(N - p) : std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd ZtPhi_inv = (Z.transpose() * Phi).inverse();
  const Eigen::MatrixXd cov = ZtPhi_inv * (Z.transpose() * Z) * ZtPhi_inv.transpose();
  fit.standard_errors = (sigma2 * cov.diagonal()).cwiseSqrt();
  return fit;
}

}  // namespace fftune
