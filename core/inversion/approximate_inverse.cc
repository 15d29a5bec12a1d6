#include "core/inversion/approximate_inverse.h"

#include <vector>

#include "core/common/error.h"
#include "core/lti/conversions.h"
#include "core/lti/polynomial.h"

namespace fftune {
namespace {

using Complex = std::complex<double>;

/// ∏(1 − z_i): B_u(1) for monic B_u (real for conjugate-closed roots).
double value_at_one(const Eigen::VectorXcd& roots) {
  Complex v = 1.0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) v *= (1.0 - roots(i));
  return v.real();
}

/// ∏(−z_i) (real for conjugate-closed roots).
double product_of_negated(const Eigen::VectorXcd& roots) {
  Complex v = 1.0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) v *= -roots(i);
  return v.real();
}

/// Builds z^p G(z) from the roots of the numerator and denominator of an improper F, where
/// p = #num − #den ≥ 0 poles at the origin are added to make G proper.
PreviewFilter make_preview(const Eigen::VectorXcd& num_roots, const Eigen::VectorXcd& den_roots, double gain,
                           double sample_time_s) {
  const Eigen::Index p = std::max<Eigen::Index>(0, num_roots.size() - den_roots.size());
  const Eigen::VectorXcd den = concatenate_roots({den_roots, Eigen::VectorXcd::Zero(p)});
  return PreviewFilter(Zpk(num_roots, den, gain, TimeBase::discrete(sample_time_s)), static_cast<int>(p));
}

void require_invertible(const ZeroFactorization& f) {
  FFTUNE_CHECK_ARG(f.relative_degree >= 0, "plant", "is improper (more zeros than poles)");
}

/// Reciprocals 1/z_u (z_u ≠ 0 since |z_u| ≥ radius > 0).
Eigen::VectorXcd reciprocals(const Eigen::VectorXcd& roots) { return roots.cwiseInverse(); }

}  // namespace

ZeroFactorization factorize_zeros(const Zpk& plant, double radius) {
  FFTUNE_CHECK_ARG(plant.time_base().is_discrete(), "plant", "approximate inversion needs a discrete-time plant");
  FFTUNE_CHECK_ARG(plant.gain() != 0.0, "plant", "has zero gain: nothing to invert");
  FFTUNE_CHECK_ARG(radius > 0.0 && std::isfinite(radius), "radius", "must be finite and > 0");
  std::vector<Complex> stable, unstable;
  for (Eigen::Index i = 0; i < plant.zeros().size(); ++i) {
    (std::abs(plant.zeros()(i)) < radius ? stable : unstable).push_back(plant.zeros()(i));
  }
  auto to_vector = [](const std::vector<Complex>& v) {
    Eigen::VectorXcd out(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i];
    return out;
  };
  return ZeroFactorization{to_vector(stable), to_vector(unstable), plant.poles(), plant.gain(), plant.relative_degree(),
                           plant.time_base().sample_time_s()};
}

PreviewFilter nmpzitc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  return make_preview(f.poles, f.stable_zeros, 1.0 / (f.gain * value_at_one(f.unstable_zeros)), f.sample_time_s);
}

PreviewFilter zpetc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  // B_u(z^{-1}) = ∏(z^{-1} − z_u) = z^{-nu} ∏(1 − z_u z) = z^{-nu} ∏(−z_u) ∏(z − 1/z_u).
  const Eigen::Index nu = f.unstable_zeros.size();
  const double bu1 = value_at_one(f.unstable_zeros);
  const double gain = product_of_negated(f.unstable_zeros) / (f.gain * bu1 * bu1);
  const Eigen::VectorXcd num = concatenate_roots({f.poles, reciprocals(f.unstable_zeros)});
  const Eigen::VectorXcd den = concatenate_roots({f.stable_zeros, Eigen::VectorXcd::Zero(nu)});
  return make_preview(num, den, gain, f.sample_time_s);
}

PreviewFilter zmetc(const Zpk& plant, double radius) {
  const ZeroFactorization f = factorize_zeros(plant, radius);
  require_invertible(f);
  // B_u*(z) = ∏(1 − z_u z) = ∏(−z_u) ∏(z − 1/z_u).
  const double gain = 1.0 / (f.gain * product_of_negated(f.unstable_zeros));
  const Eigen::VectorXcd den = concatenate_roots({f.stable_zeros, reciprocals(f.unstable_zeros)});
  return make_preview(f.poles, den, gain, f.sample_time_s);
}

Zpk siso_zpk(const StateSpace& plant) {
  FFTUNE_CHECK_ARG(plant.is_siso(), "plant", "approximate inverses (ZPETC, ZMETC, NMPZITC) are SISO");
  return to_zpk(plant);
}

}  // namespace fftune
