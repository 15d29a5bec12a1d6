#pragma once
/// @file
/// Real polynomials with coefficients in descending powers, p(x) = c[0] x^n + c[1] x^(n-1) + … + c[n],
/// the convention of DESIGN.md's models ("num/den in descending powers of z (or s)").

#include <Eigen/Core>
#include <complex>
#include <initializer_list>

namespace fftune {

/// Removes leading coefficients that are exactly zero (keeps at least one coefficient).
Eigen::VectorXd poly_trim(const Eigen::Ref<const Eigen::VectorXd>& c);

/// Degree after trimming exact leading zeros; the zero polynomial has degree 0.
int poly_degree(const Eigen::Ref<const Eigen::VectorXd>& c);

/// Product a·b (convolution of coefficient vectors).
Eigen::VectorXd poly_multiply(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b);

/// Sum a + b, aligned at the constant term.
Eigen::VectorXd poly_add(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b);

/// p(x) by Horner's rule.
std::complex<double> poly_evaluate(const Eigen::Ref<const Eigen::VectorXd>& c, std::complex<double> x);

/// Monic polynomial with the given roots, ∏(x − r_i). The roots must be closed under complex
/// conjugation (to 1e-9 relative), so that the coefficients are real.
/// @throws InvalidArgument("roots") if they are not, or if a root is not finite.
Eigen::VectorXd poly_from_roots(const Eigen::Ref<const Eigen::VectorXcd>& roots);

/// Roots of p (trimmed of exact leading zeros), from the eigenvalues of the balanced companion
/// matrix (Eigen's PolynomialSolver). Roots of multiplicity k are accurate to about eps^(1/k).
/// Exact trailing zero coefficients give exact roots at 0.
/// @throws InvalidArgument("coefficients") if a coefficient is not finite.
Eigen::VectorXcd poly_roots(const Eigen::Ref<const Eigen::VectorXd>& c);

/// The root vectors one after the other (e.g. the zeros of several factors).
Eigen::VectorXcd concatenate_roots(std::initializer_list<Eigen::VectorXcd> parts);

/// Reverses the coefficient order: x^n p(1/x) (the "reciprocal" polynomial; its roots are 1/r_i).
Eigen::VectorXd poly_reverse(const Eigen::Ref<const Eigen::VectorXd>& c);

/// Pairs roots into conjugate pairs and real roots. Roots whose imaginary part is below
/// tol·max(1,|r|) are taken as real (their imaginary part set to zero); every other root must have a
/// conjugate partner within tolerance. Output order: real roots, then pairs (r, conj r) with Im r > 0.
/// @throws InvalidArgument(field) if a complex root has no conjugate partner.
Eigen::VectorXcd sort_conjugate_pairs(const Eigen::Ref<const Eigen::VectorXcd>& roots, const char* field,
                                      double tol = 1e-9);

}  // namespace fftune
