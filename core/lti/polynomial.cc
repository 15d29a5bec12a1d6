#include "core/lti/polynomial.h"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/Polynomials>
#include <vector>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/common/format.h"

namespace fftune {

Eigen::VectorXd poly_trim(const Eigen::Ref<const Eigen::VectorXd>& c) {
  Eigen::Index first = 0;
  while (first + 1 < c.size() && c(first) == 0.0) ++first;
  if (c.size() == 0) return Eigen::VectorXd::Zero(1);
  return c.tail(c.size() - first);
}

int poly_degree(const Eigen::Ref<const Eigen::VectorXd>& c) {
  return static_cast<int>(poly_trim(c).size()) - 1;
}

Eigen::VectorXd poly_multiply(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (a.size() == 0 || b.size() == 0) return Eigen::VectorXd::Zero(1);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i) out.segment(i, b.size()) += a(i) * b;
  return out;
}

Eigen::VectorXd poly_add(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) {
  const Eigen::Index n = std::max(a.size(), b.size());
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  out.tail(a.size()) += a;
  out.tail(b.size()) += b;
  return out;
}

std::complex<double> poly_evaluate(const Eigen::Ref<const Eigen::VectorXd>& c, std::complex<double> x) {
  std::complex<double> acc = 0.0;
  for (Eigen::Index i = 0; i < c.size(); ++i) acc = acc * x + c(i);
  return acc;
}

Eigen::VectorXd poly_from_roots(const Eigen::Ref<const Eigen::VectorXcd>& roots) {
  require_finite(roots, "roots");
  const Eigen::VectorXcd sorted = sort_conjugate_pairs(roots, "roots");
  Eigen::VectorXd p = Eigen::VectorXd::Ones(1);
  Eigen::Index i = 0;
  while (i < sorted.size()) {
    if (sorted(i).imag() == 0.0) {
      Eigen::Vector2d f(1.0, -sorted(i).real());
      p = poly_multiply(p, f);
      ++i;
    } else {
      const std::complex<double> r = sorted(i);
      Eigen::Vector3d f(1.0, -2.0 * r.real(), std::norm(r));
      p = poly_multiply(p, f);
      i += 2;
    }
  }
  return p;
}

Eigen::VectorXcd poly_roots(const Eigen::Ref<const Eigen::VectorXd>& c) {
  require_finite(c, "coefficients");
  Eigen::VectorXd p = poly_trim(c);
  const int degree = static_cast<int>(p.size()) - 1;
  if (degree <= 0) return Eigen::VectorXcd(0);
  // Exact zero roots from trailing zeros: the companion eigenvalues would only approximate them.
  int zero_roots = 0;
  while (zero_roots < degree && p(degree - zero_roots) == 0.0) ++zero_roots;
  const int reduced = degree - zero_roots;
  Eigen::VectorXcd out(degree);
  out.tail(zero_roots).setZero();
  if (reduced == 1) {
    out(0) = -p(1) / p(0);
  } else if (reduced > 1) {
    // PolynomialSolver wants ascending coefficients.
    Eigen::VectorXd ascending = p.head(reduced + 1).reverse();
    Eigen::PolynomialSolver<double, Eigen::Dynamic> solver(ascending);
    out.head(reduced) = solver.roots();
  }
  return out;
}

Eigen::VectorXcd concatenate_roots(std::initializer_list<Eigen::VectorXcd> parts) {
  Eigen::Index n = 0;
  for (const auto& p : parts) n += p.size();
  Eigen::VectorXcd out(n);
  Eigen::Index k = 0;
  for (const auto& p : parts) {
    out.segment(k, p.size()) = p;
    k += p.size();
  }
  return out;
}

Eigen::VectorXd poly_reverse(const Eigen::Ref<const Eigen::VectorXd>& c) { return c.reverse(); }

Eigen::VectorXcd sort_conjugate_pairs(const Eigen::Ref<const Eigen::VectorXcd>& roots, const char* field, double tol) {
  std::vector<std::complex<double>> real_roots;
  std::vector<std::complex<double>> upper;
  std::vector<std::complex<double>> lower;
  for (Eigen::Index i = 0; i < roots.size(); ++i) {
    const std::complex<double> r = roots(i);
    const double scale = std::max(1.0, std::abs(r));
    if (std::abs(r.imag()) <= tol * scale) {
      real_roots.emplace_back(r.real(), 0.0);
    } else if (r.imag() > 0) {
      upper.push_back(r);
    } else {
      lower.push_back(r);
    }
  }
  FFTUNE_CHECK_ARG(upper.size() == lower.size(), field,
                   "complex roots are not closed under conjugation (" + std::to_string(upper.size()) +
                       " with positive and " + std::to_string(lower.size()) + " with negative imaginary part)");
  std::sort(real_roots.begin(), real_roots.end(), [](auto a, auto b) { return a.real() < b.real(); });
  Eigen::VectorXcd out(roots.size());
  Eigen::Index k = 0;
  for (const auto& r : real_roots) out(k++) = r;
  std::vector<bool> used(lower.size(), false);
  for (const auto& r : upper) {
    // Nearest unused conjugate partner.
    std::size_t best = lower.size();
    double best_distance = 0.0;
    for (std::size_t j = 0; j < lower.size(); ++j) {
      if (used[j]) continue;
      const double distance = std::abs(std::conj(lower[j]) - r);
      if (best == lower.size() || distance < best_distance) {
        best = j;
        best_distance = distance;
      }
    }
    const double scale = std::max(1.0, std::abs(r));
    FFTUNE_CHECK_ARG(best_distance <= std::sqrt(tol) * scale, field,
                     "root (" + format_number(r.real()) + ", " + format_number(r.imag()) +
                         ") has no complex-conjugate partner");
    used[best] = true;
    // Use the average so the pair is exactly conjugate.
    const std::complex<double> avg = 0.5 * (r + std::conj(lower[best]));
    out(k++) = avg;
    out(k++) = std::conj(avg);
  }
  return out;
}

}  // namespace fftune
