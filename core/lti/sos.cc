#include "core/lti/sos.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/common/checks.h"
#include "core/common/error.h"
#include "core/lti/polynomial.h"

namespace fftune {

namespace {

// A root of a real polynomial: a real one, or a complex one standing for itself and its
// conjugate (Im > 0).
struct Root {
  std::complex<double> value;
  bool real() const { return value.imag() == 0.0; }
  int count() const { return real() ? 1 : 2; }
};

// The non-zero roots as sort_conjugate_pairs orders them, one entry per real root or pair.
std::vector<Root> roots_of(const Eigen::Ref<const Eigen::VectorXcd>& roots, const char* field) {
  require_finite(roots, field);
  const Eigen::VectorXcd sorted = sort_conjugate_pairs(roots, field);
  std::vector<Root> out;
  for (Eigen::Index i = 0; i < sorted.size(); ++i) {
    const std::complex<double> r = sorted(i);
    if (r == 0.0) continue;
    if (r.imag() == 0.0) {
      out.push_back({r});
    } else {
      out.push_back({r.imag() > 0 ? r : std::conj(r)});
      ++i;  // its partner follows it
    }
  }
  return out;
}

int root_count(const std::vector<Root>& roots) {
  int n = 0;
  for (const Root& r : roots) n += r.count();
  return n;
}

double distance_to_circle(const Root& r) { return std::abs(1.0 - std::abs(r.value)); }

// (1 − r1 w)(1 − r2 w) = 1 + c1 w + c2 w² for a pair {r, r̄} or two real roots.
void factor(const Root& r1, const Root* r2, double& c1, double& c2) {
  if (!r1.real()) {
    c1 = -2.0 * r1.value.real();
    c2 = std::norm(r1.value);
  } else if (r2) {
    c1 = -(r1.value.real() + r2->value.real());
    c2 = r1.value.real() * r2->value.real();
  } else {
    c1 = -r1.value.real();
    c2 = 0.0;
  }
  c1 += 0.0;  // −0 (from padding roots at 0) as +0
  c2 += 0.0;
}

// Index of the root nearest to p among those that pass `accept`, or npos.
template <typename Accept>
std::size_t nearest(const std::vector<Root>& roots, std::complex<double> p, Accept accept) {
  std::size_t best = roots.size();
  double best_distance = 0.0;
  for (std::size_t i = 0; i < roots.size(); ++i) {
    if (!accept(roots[i])) continue;
    const double d = std::abs(roots[i].value - p);
    if (best == roots.size() || d < best_distance) {
      best = i;
      best_distance = d;
    }
  }
  return best;
}

// Quadruple precision (113-bit mantissa) where the compiler has it (GCC and Clang on x86-64: soft
// float, ~50 ns an operation), else long double. Only the root refinement below uses it.
#if defined(__SIZEOF_FLOAT128__)
using Wide = __float128;
#else
using Wide = long double;
#endif

template <typename Real>
struct XComplex {
  Real re = 0, im = 0;
  XComplex operator+(const XComplex& o) const { return {re + o.re, im + o.im}; }
  XComplex operator-(const XComplex& o) const { return {re - o.re, im - o.im}; }
  XComplex operator*(const XComplex& o) const { return {re * o.re - im * o.im, re * o.im + im * o.re}; }
  XComplex operator/(const XComplex& o) const {
    const Real d = o.re * o.re + o.im * o.im;
    return {(re * o.re + im * o.im) / d, (im * o.re - re * o.im) / d};
  }
  long double abs() const { return std::hypot(static_cast<long double>(re), static_cast<long double>(im)); }
  bool zero() const { return re == 0 && im == 0; }
};

// p(x) and p'(x) by Horner (descending coefficients).
template <typename Real>
void horner(const Eigen::Ref<const Eigen::VectorXd>& c, const XComplex<Real>& x, XComplex<Real>& p, XComplex<Real>& dp) {
  p = {};
  dp = {};
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    dp = dp * x + p;
    p = p * x + XComplex<Real>{static_cast<Real>(c(i)), 0};
  }
}

// |p(r)| / Σ|c_k||r|^k: the relative backward error of r as a root of p.
long double backward_error(const Eigen::Ref<const Eigen::VectorXd>& c, std::complex<double> r) {
  XComplex<Wide> p, dp;
  horner<Wide>(c, {static_cast<Wide>(r.real()), static_cast<Wide>(r.imag())}, p, dp);
  long double scale = 0.0L;
  const long double m = static_cast<long double>(std::abs(r));
  for (Eigen::Index i = 0; i < c.size(); ++i) scale = scale * m + std::abs(static_cast<long double>(c(i)));
  return scale > 0.0L ? p.abs() / scale : 0.0L;
}

// Aberth–Ehrlich sweeps in precision Real on the roots r (updated in place, Gauss–Seidel order)
// until the largest relative step is below `tolerance`, at most `sweeps` times.
template <typename Real>
void aberth(const Eigen::Ref<const Eigen::VectorXd>& c, std::vector<XComplex<Real>>& r, int sweeps, long double tolerance) {
  using C = XComplex<Real>;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    long double largest_step = 0.0L;
    for (std::size_t i = 0; i < r.size(); ++i) {
      C p, dp;
      horner<Real>(c, r[i], p, dp);
      if (p.zero() || dp.zero()) continue;
      const C w = p / dp;
      C repulsion;
      for (std::size_t j = 0; j < r.size(); ++j) {
        const C difference = r[i] - r[j];
        if (j != i && !difference.zero()) repulsion = repulsion + C{1, 0} / difference;
      }
      const C step = w / (C{1, 0} - w * repulsion);
      const long double size = step.abs();
      if (!std::isfinite(size)) continue;
      r[i] = r[i] - step;
      largest_step = std::max(largest_step, size / std::max(1.0L, r[i].abs()));
    }
    if (largest_step < tolerance) return;
  }
}

// The companion eigenvalues refined as simultaneous roots of the given coefficients (Aberth–
// Ehrlich: sweeps in long double to its rounding level, then two in __float128). The eigenvalues
// are the exact roots of a polynomial within ~n·eps·‖c‖ of c; for roots clustered near z = 1 (a
// ΔF's slow poles) that moves them by 1e-6 … 1e-4 (condition numbers 1e10 … 1e12), so that B/A of
// the sections would differ from B/A of the coefficients by as much near ω = 0 — and the direct
// form of the coefficients, run in double, does. The iteration converges to the roots of c
// itself, each root repelled by the others (a cluster does not collapse onto one root); the
// result is kept only if it lowers the largest backward error, then made exactly
// conjugate-symmetric. Cost: ~1.7 ms for a polynomial of degree 20 (x86-64, soft-float quad).
Eigen::VectorXcd polished_roots(const Eigen::Ref<const Eigen::VectorXd>& c) {
  const Eigen::VectorXcd start = poly_roots(c);
  const Eigen::Index n = start.size();
  if (n < 2) return start;
  std::vector<XComplex<long double>> r80(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) r80[static_cast<std::size_t>(i)] = {static_cast<long double>(start(i).real()), static_cast<long double>(start(i).imag())};
  aberth<long double>(c, r80, 30, 1e-18L);
  std::vector<XComplex<Wide>> r(r80.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = {static_cast<Wide>(r80[i].re), static_cast<Wide>(r80[i].im)};
  aberth<Wide>(c, r, 2, 0.0L);
  long double before = 0.0L, after = 0.0L;
  Eigen::VectorXcd out(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const XComplex<Wide>& ri = r[static_cast<std::size_t>(i)];
    out(i) = std::complex<double>(static_cast<double>(ri.re), static_cast<double>(ri.im));
    before = std::max(before, backward_error(c, start(i)));
    after = std::max(after, backward_error(c, out(i)));
  }
  if (!out.allFinite() || !(after <= before)) return start;
  try {
    return sort_conjugate_pairs(out, "roots");
  } catch (const InvalidArgument&) {
    return start;  // the iteration broke a conjugate pair apart: keep the eigenvalues
  }
}

}  // namespace

std::complex<double> SosFilter::evaluate(std::complex<double> z) const {
  const std::complex<double> w = 1.0 / z;
  std::complex<double> h = gain * std::pow(w, delay);
  for (const SecondOrderSection& s : sections) h *= (s.b0 + w * (s.b1 + w * s.b2)) / (1.0 + w * (s.a1 + w * s.a2));
  return h;
}

Eigen::VectorXcd SosFilter::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  Eigen::VectorXcd h(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i)
    h(i) = evaluate(std::polar(1.0, 2.0 * std::numbers::pi * frequencies_hz(i) * sample_time_s));
  return h;
}

Eigen::MatrixXd SosFilter::matrix() const {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(sections.size()), 6);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const SecondOrderSection& s = sections[i];
    m.row(static_cast<Eigen::Index>(i)) << s.b0, s.b1, s.b2, 1.0, s.a1, s.a2;
  }
  return m;
}

Eigen::VectorXd SosFilter::numerator() const {
  Eigen::VectorXd p = Eigen::VectorXd::Zero(delay + 1);
  p(delay) = gain;
  for (const SecondOrderSection& s : sections) p = poly_multiply(p, Eigen::Vector3d(s.b0, s.b1, s.b2));
  return p;
}

Eigen::VectorXd SosFilter::denominator() const {
  Eigen::VectorXd p = Eigen::VectorXd::Ones(1);
  for (const SecondOrderSection& s : sections) p = poly_multiply(p, Eigen::Vector3d(1.0, s.a1, s.a2));
  return p;
}

bool SosFilter::is_stable() const {
  for (const SecondOrderSection& s : sections)
    if (!(std::abs(s.a2) < 1.0 && std::abs(s.a1) < 1.0 + s.a2)) return false;
  return true;
}

SosFilter sos_from_roots(const Eigen::Ref<const Eigen::VectorXcd>& zeros, const Eigen::Ref<const Eigen::VectorXcd>& poles, double gain,
                         int delay, double sample_time_s) {
  FFTUNE_CHECK_ARG(delay >= 0, "delay", "must be >= 0, got " + std::to_string(delay));
  FFTUNE_CHECK_ARG(std::isfinite(gain), "gain", "must be finite");
  require_positive(sample_time_s, "sample_time_s");
  std::vector<Root> z = roots_of(zeros, "zeros"), p = roots_of(poles, "poles");
  // Pad with roots at 0 (factors 1) to as many zeros as poles, an even number of each, so that
  // every section takes two of each (a first-order section holds a 0 of each).
  const int count = std::max(root_count(z), root_count(p));
  const int padded = count + count % 2;
  while (root_count(z) < padded) z.push_back({0.0});
  while (root_count(p) < padded) p.push_back({0.0});

  SosFilter out;
  out.gain = gain;
  out.delay = delay;
  out.sample_time_s = sample_time_s;
  // Worst (nearest the unit circle) first; reversed at the end.
  while (!p.empty()) {
    std::size_t i1 = 0;
    for (std::size_t i = 1; i < p.size(); ++i)
      if (distance_to_circle(p[i]) < distance_to_circle(p[i1])) i1 = i;
    const Root p1 = p[i1];
    p.erase(p.begin() + static_cast<std::ptrdiff_t>(i1));
    std::optional<Root> p2;
    if (p1.real()) {
      // The other real pole nearest the circle (one exists: the real poles are even in number).
      std::size_t i2 = p.size();
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p[i].real() && (i2 == p.size() || distance_to_circle(p[i]) < distance_to_circle(p[i2]))) i2 = i;
      if (i2 < p.size()) {
        p2 = p[i2];
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i2));
      }
    }
    SecondOrderSection s;
    factor(p1, p2 ? &*p2 : nullptr, s.a1, s.a2);
    // The zero nearest the first pole, with its conjugate or with the next real zero nearest it.
    const std::size_t j1 = nearest(z, p1.value, [](const Root&) { return true; });
    if (j1 < z.size()) {
      const Root z1 = z[j1];
      z.erase(z.begin() + static_cast<std::ptrdiff_t>(j1));
      std::optional<Root> z2;
      if (z1.real()) {
        const std::size_t j2 = nearest(z, p1.value, [](const Root& r) { return r.real(); });
        if (j2 < z.size()) {
          z2 = z[j2];
          z.erase(z.begin() + static_cast<std::ptrdiff_t>(j2));
        }
      }
      factor(z1, z2 ? &*z2 : nullptr, s.b1, s.b2);
    }
    out.sections.push_back(s);
  }
  std::reverse(out.sections.begin(), out.sections.end());
  // Sections of padding only (1/1) carry nothing.
  out.sections.erase(std::remove_if(out.sections.begin(), out.sections.end(),
                                    [](const SecondOrderSection& s) { return s.b1 == 0.0 && s.b2 == 0.0 && s.a1 == 0.0 && s.a2 == 0.0; }),
                     out.sections.end());
  return out;
}

SosFilter sos_from_polynomials(const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::VectorXd>& a,
                               double sample_time_s) {
  FFTUNE_CHECK_ARG(b.size() >= 1, "b", "the numerator has no coefficients");
  FFTUNE_CHECK_ARG(a.size() >= 1 && a(0) != 0.0, "a", "the denominator's leading coefficient a_0 must be non-zero");
  require_finite(b, "b");
  require_finite(a, "a");
  // Leading zeros of b(z^{-1}) are a delay; trailing zeros of either are roots at 0 (factors 1).
  Eigen::Index first = 0;
  while (first < b.size() && b(first) == 0.0) ++first;
  if (first == b.size()) return sos_from_roots(Eigen::VectorXcd(0), Eigen::VectorXcd(0), 0.0, 0, sample_time_s);
  Eigen::Index last = b.size() - 1;
  while (b(last) == 0.0) --last;
  Eigen::Index a_last = a.size() - 1;
  while (a_last > 0 && a(a_last) == 0.0) --a_last;
  // b_first + … + b_last w^{last−first} = b_first ∏(1 − z_i w) with z_i the roots of
  // b_first x^{k} + … + b_last (descending powers of x = 1/w); likewise for a.
  const Eigen::VectorXcd zeros = polished_roots(b.segment(first, last - first + 1));
  const Eigen::VectorXcd poles = polished_roots(a.head(a_last + 1));
  return sos_from_roots(zeros, poles, b(first) / a(0), static_cast<int>(first), sample_time_s);
}

SosFilter sos_from_zpk(const Zpk& g) {
  FFTUNE_CHECK_ARG(g.time_base().is_discrete(), "causal", "second-order sections are discrete-time");
  FFTUNE_CHECK_ARG(g.relative_degree() >= 0, "causal",
                   "has more zeros (" + std::to_string(g.zeros().size()) + ") than poles (" + std::to_string(g.poles().size()) +
                       "): it is not causal");
  // k ∏(z − z_i)/∏(z − p_i) = k z^{−(#p − #z)} ∏(1 − z_i z^{-1})/∏(1 − p_i z^{-1}).
  return sos_from_roots(g.zeros(), g.poles(), g.gain(), g.relative_degree(), g.time_base().sample_time_s());
}

Eigen::VectorXd sos_filter(const SosFilter& filter, const Eigen::Ref<const Eigen::VectorXd>& x) {
  const Eigen::Index N = x.size();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(N);
  const std::size_t L = filter.sections.size();
  std::vector<double> s1(L, 0.0), s2(L, 0.0);
  for (Eigen::Index k = filter.delay; k < N; ++k) {
    double v = filter.gain * x(k - filter.delay);
    for (std::size_t i = 0; i < L; ++i) {
      const SecondOrderSection& s = filter.sections[i];
      const double yk = s.b0 * v + s1[i];
      s1[i] = s.b1 * v - s.a1 * yk + s2[i];
      s2[i] = s.b2 * v - s.a2 * yk;
      v = yk;
    }
    y(k) = v;
  }
  return y;
}

Signal sos_filter(const SosFilter& filter, const Signal& x) {
  require_sample_time(x, filter.sample_time_s, "signal");
  Eigen::MatrixXd y(x.length(), x.channels());
  for (Eigen::Index c = 0; c < x.channels(); ++c) y.col(c) = sos_filter(filter, x.samples().col(c));
  return Signal(std::move(y), x.sample_time_s());
}

}  // namespace fftune
