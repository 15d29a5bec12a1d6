#include "core/presets/design_helpers.h"

#include <cmath>
#include <numbers>

#include "core/lti/polynomial.h"

namespace fftune::preset_design {

using Complex = std::complex<double>;

Eigen::VectorXcd pair_at(double radius, double frequency_hz, double sample_time_s) {
  const double theta = 2.0 * std::numbers::pi * frequency_hz * sample_time_s;
  Eigen::VectorXcd out(2);
  out << std::polar(radius, theta), std::polar(radius, -theta);
  return out;
}

Eigen::VectorXcd quadratic_roots(double a1, double a0) {
  const Complex disc = std::sqrt(Complex(a1 * a1 - 4.0 * a0, 0.0));
  Eigen::VectorXcd out(2);
  out << 0.5 * (-a1 + disc), 0.5 * (-a1 - disc);
  if (std::abs(out(0).imag()) < 1e-300) {
    out(0) = out(0).real();
    out(1) = out(1).real();
  }
  return out;
}

Eigen::VectorXcd roots(std::initializer_list<Eigen::VectorXcd> parts) { return concatenate_roots(parts); }

Eigen::VectorXcd real_root(double r) { return Eigen::VectorXcd::Constant(1, Complex(r, 0.0)); }

namespace {
Complex product_at_one(const Eigen::VectorXcd& r) {
  Complex v = 1.0;
  for (Eigen::Index i = 0; i < r.size(); ++i) v *= 1.0 - r(i);
  return v;
}
Zpk unit_dc(const Eigen::VectorXcd& zeros, const Eigen::VectorXcd& poles, double sample_time_s) {
  const double gain = (product_at_one(poles) / product_at_one(zeros)).real();
  return Zpk(zeros, poles, gain, TimeBase::discrete(sample_time_s));
}
}  // namespace

Zpk notch(double frequency_hz, double zero_radius, double pole_damping, double sample_time_s) {
  const double w = 2.0 * std::numbers::pi * frequency_hz;
  const double pole_radius = std::exp(-pole_damping * w * sample_time_s);
  return unit_dc(pair_at(zero_radius, frequency_hz, sample_time_s), pair_at(pole_radius, frequency_hz, sample_time_s),
                 sample_time_s);
}

Zpk pi_controller(double gain, double integrator_zero_hz, double sample_time_s) {
  const double zi = std::exp(-2.0 * std::numbers::pi * integrator_zero_hz * sample_time_s);
  return Zpk(real_root(zi), real_root(1.0), gain, TimeBase::discrete(sample_time_s));
}

Zpk lead(double zero_hz, double pole_hz, double sample_time_s) {
  const double z = std::exp(-2.0 * std::numbers::pi * zero_hz * sample_time_s);
  const double p = std::exp(-2.0 * std::numbers::pi * pole_hz * sample_time_s);
  return unit_dc(real_root(z), real_root(p), sample_time_s);
}

Zpk low_pass2(double frequency_hz, double damping, double sample_time_s) {
  const double w = 2.0 * std::numbers::pi * frequency_hz * sample_time_s;
  const Complex s(-damping * w, w * std::sqrt(1.0 - damping * damping));
  Eigen::VectorXcd poles(2);
  poles << std::exp(s), std::exp(std::conj(s));
  return unit_dc(Eigen::VectorXcd(0), poles, sample_time_s);
}

Zpk product(std::initializer_list<Zpk> factors) {
  Eigen::Index nz = 0, np = 0;
  double gain = 1.0;
  for (const auto& f : factors) {
    nz += f.zeros().size();
    np += f.poles().size();
    gain *= f.gain();
  }
  Eigen::VectorXcd z(nz), p(np);
  Eigen::Index iz = 0, ip = 0;
  for (const auto& f : factors) {
    z.segment(iz, f.zeros().size()) = f.zeros();
    p.segment(ip, f.poles().size()) = f.poles();
    iz += f.zeros().size();
    ip += f.poles().size();
  }
  return Zpk(z, p, gain, factors.begin()->time_base());
}

}  // namespace fftune::preset_design
