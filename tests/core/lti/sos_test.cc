// Second-order sections (core/lti/sos.h). Truths: the coefficients b, a themselves, evaluated on
// the unit circle by Horner and run as the direct-form recursion in quadruple precision (__float128,
// 113-bit mantissa: near clustered poles even long double's Horner loses 4 digits), and the roots
// the polynomials were built from.
#include "core/lti/sos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "core/lti/polynomial.h"
#include "core/lti/transfer_function.h"
#include "core/signal/filter.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;
using cd = std::complex<double>;

constexpr double kT = 2e-4;

Eigen::VectorXcd pairs_and_reals(std::initializer_list<std::pair<double, double>> polar_pairs, std::initializer_list<double> reals) {
  Eigen::VectorXcd r(static_cast<Eigen::Index>(2 * polar_pairs.size() + reals.size()));
  Eigen::Index k = 0;
  for (auto [radius, angle] : polar_pairs) {
    r(k++) = std::polar(radius, angle);
    r(k++) = std::polar(radius, -angle);
  }
  for (double x : reals) r(k++) = x;
  return r;
}

// A ΔF-like filter b(z^{-1})/a(z^{-1}) from its roots: ∏(1 − r z^{-1}) in ascending powers of z^{-1}
// has the coefficients of ∏(x − r) in descending powers of x.
struct Model {
  const char* name;
  Eigen::VectorXd b, a;
  Eigen::VectorXcd zeros, poles;
  double gain;
  int delay;
};

Model model(const char* name, const Eigen::VectorXcd& zeros, const Eigen::VectorXcd& poles, double gain, int delay) {
  const Eigen::VectorXd num = gain * poly_from_roots(zeros);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(delay + num.size());
  b.tail(num.size()) = num;
  return {name, b, poly_from_roots(poles), zeros, poles, gain, delay};
}

std::vector<Model> models() {
  return {
      // Well separated: a resonance near the unit circle, a non-minimum-phase zero pair, a delay.
      model("separated",
            pairs_and_reals({{1.02, 0.3}, {0.9, 2.0}}, {-0.8}), pairs_and_reals({{0.999, 0.05}, {0.95, 0.6}}, {0.5, -0.3}), 3e-7, 2),
      // Poles clustered near z = 1 (slow dynamics, as a high-order ΔF at 5 kHz may have), more
      // zeros than poles (m = 12 > n = 10). Its double coefficients determine the poles near 1 only
      // to ~1e-5 (condition ~1e11), and the direct form run in double loses as many digits.
      model("clustered",
            pairs_and_reals({{0.97, 0.02}, {0.9, 0.5}, {1.1, 0.1}, {0.6, 2.8}, {0.8, 1.5}}, {0.99, -0.5}),
            pairs_and_reals({{0.995, 0.02}, {0.98, 0.1}, {0.9, 0.3}}, {0.999, 0.95, 0.9, 0.7}), 2e-6, 0),
      // Real roots only, odd counts (a first-order section).
      model("real", pairs_and_reals({}, {0.3, -0.7, 0.95}), pairs_and_reals({}, {0.8, 0.9, -0.2, 0.5, 0.1}), -4.0, 1),
  };
}

// The ΔF the pipeline job stores on dai-double-mass for seed 000's trajectory one (d = 7, m = 15,
// n = 1), as GET /controllers/{id} gives it: its roots are not known beforehand.
Model pipeline_deltaf() {
  Eigen::VectorXd b(16);
  b << -1.1492317223922473e-09, 2.473694918266353e-09, -1.4579299752371455e-08, 2.340023046635832e-08, -7.670908687440641e-08,
      3.229579584663439e-07, -1.1065445103198603e-07, 6.805633386192656e-07, -2.597679043743912e-06, 2.69410705009678e-06,
      -1.2444517137047661e-06, 4.537504643963546e-07, -1.6128293951253195e-07, 5.6215843416585254e-08, -1.8502412855322192e-08,
      4.945891198042515e-09;
  return {"pipeline", b, Eigen::Vector2d(1.0, -0.9997633279291048), Eigen::VectorXcd(0), Eigen::VectorXcd(0), b(0), 0};
}

std::vector<Model> all_models() {
  std::vector<Model> m = models();
  m.push_back(pipeline_deltaf());
  return m;
}

// Quadruple precision where the compiler has it (GCC and Clang on x86-64), else long double.
#if defined(__SIZEOF_FLOAT128__)
using Quad = __float128;
#else
using Quad = long double;
#endif
struct QComplex {
  Quad re = 0, im = 0;
  QComplex operator+(const QComplex& o) const { return {re + o.re, im + o.im}; }
  QComplex operator*(const QComplex& o) const { return {re * o.re - im * o.im, re * o.im + im * o.re}; }
  QComplex operator/(const QComplex& o) const {
    const Quad d = o.re * o.re + o.im * o.im;
    return {(re * o.re + im * o.im) / d, (im * o.re - re * o.im) / d};
  }
};

// B(w)/A(w), w = e^{−jωT}, by Horner on the coefficients in quadruple precision.
cd direct(const Model& m, double f_hz) {
  const long double angle = -2.0L * std::numbers::pi_v<long double> * f_hz * kT;
  const QComplex w{static_cast<Quad>(std::cos(angle)), static_cast<Quad>(std::sin(angle))};
  auto eval = [&](const Eigen::VectorXd& c) {
    QComplex acc;
    for (Eigen::Index i = c.size() - 1; i >= 0; --i) acc = acc * w + QComplex{static_cast<Quad>(c(i)), 0};
    return acc;
  };
  const QComplex h = eval(m.b) / eval(m.a);
  return {static_cast<double>(h.re), static_cast<double>(h.im)};
}

Eigen::VectorXd frequencies() {
  // 0 … Nyquist, log-spaced from 0.01 Hz (the clustered poles' band) plus linear points.
  Eigen::VectorXd f(1200);
  for (int i = 0; i < 600; ++i) f(i) = 0.01 * std::pow(2500.0 / 0.01, i / 599.0);
  for (int i = 0; i < 600; ++i) f(600 + i) = 2500.0 * i / 599.0;
  return f;
}

// Direct-form II transposed on b, a in quadruple precision, zero initial state.
Eigen::VectorXd filter_quad(const Eigen::VectorXd& b, const Eigen::VectorXd& a, const Eigen::VectorXd& x) {
  const Eigen::Index L = std::max(b.size(), a.size());
  std::vector<Quad> bb(L, 0), aa(L, 0), s(L, 0);
  for (Eigen::Index i = 0; i < b.size(); ++i) bb[i] = static_cast<Quad>(b(i)) / static_cast<Quad>(a(0));
  for (Eigen::Index i = 0; i < a.size(); ++i) aa[i] = static_cast<Quad>(a(i)) / static_cast<Quad>(a(0));
  Eigen::VectorXd y(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const Quad v = x(k);
    const Quad yk = bb[0] * v + s[0];
    for (Eigen::Index i = 0; i + 1 < L - 1; ++i) s[i] = s[i + 1] + bb[i + 1] * v - aa[i + 1] * yk;
    if (L > 1) s[L - 2] = bb[L - 1] * v - aa[L - 1] * yk;
    y(k) = static_cast<double>(yk);
  }
  return y;
}

// A snap-like input: bursts of ±1e6 with rests between, and a random part.
Eigen::VectorXd test_input(Eigen::Index N) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 0; k < N; ++k) x(k) = ((k / 200) % 3 == 0 ? ((k / 600) % 2 ? 1e6 : -1e6) : 0.0) + 1e4 * g(rng);
  return x;
}

TEST(Sos, FrequencyResponseMatchesTheDirectlyEvaluatedPolynomials) {
  const Eigen::VectorXd f = frequencies();
  for (const Model& m : all_models()) {
    const SosFilter s = sos_from_polynomials(m.b, m.a, kT);
    const Eigen::VectorXcd h = s.frequency_response(f);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < f.size(); ++i) worst = std::max(worst, std::abs(h(i) - direct(m, f(i))) / std::abs(direct(m, f(i))));
    EXPECT_LT(worst, 1e-11) << m.name;
    std::cout << "[ measured ] " << m.name << ": max relative |H_sos − B/A| = " << worst << " over " << f.size() << " frequencies\n";
  }
}

// |p(r)| / Σ|c_k||r|^k in quadruple precision: how far the coefficients are from having r as a root.
double backward_error(const Eigen::VectorXd& descending, cd r) {
  const QComplex x{static_cast<Quad>(r.real()), static_cast<Quad>(r.imag())};
  QComplex acc;
  long double scale = 0.0L;
  for (Eigen::Index i = 0; i < descending.size(); ++i) {
    acc = acc * x + QComplex{static_cast<Quad>(descending(i)), 0};
    scale = scale * std::abs(r) + std::abs(descending(i));
  }
  return static_cast<double>(std::hypot(static_cast<long double>(acc.re), static_cast<long double>(acc.im)) / scale);
}

TEST(Sos, SectionsHoldTheRootsOfTheCoefficients) {
  for (const Model& m : all_models()) {
    const SosFilter s = sos_from_polynomials(m.b, m.a, kT);
    EXPECT_EQ(s.delay, m.delay) << m.name;
    EXPECT_NEAR(s.gain, m.gain, 1e-15 * std::abs(m.gain)) << m.name;
    std::vector<cd> zeros, poles;
    for (const SecondOrderSection& q : s.sections) {
      EXPECT_EQ(q.b0, 1.0);
      for (auto [c1, c2, out] : {std::tuple{q.b1, q.b2, &zeros}, std::tuple{q.a1, q.a2, &poles}}) {
        const Eigen::VectorXcd r = poly_roots(Eigen::Vector3d(1.0, c1, c2));
        for (Eigen::Index i = 0; i < r.size(); ++i)
          if (r(i) != 0.0) out->push_back(r(i));
      }
    }
    // Each a root of the coefficients as given (b from its first non-zero coefficient), to a few
    // units of rounding: the truth for every model, whatever its conditioning.
    const Eigen::VectorXd b = m.b.tail(m.b.size() - m.delay);
    for (cd z : zeros) EXPECT_LT(backward_error(b, z), 1e-15) << m.name << " zero " << z;
    for (cd p : poles) EXPECT_LT(backward_error(m.a, p), 1e-15) << m.name << " pole " << p;
    EXPECT_EQ(static_cast<Eigen::Index>(zeros.size()), b.size() - 1) << m.name;
    EXPECT_EQ(static_cast<Eigen::Index>(poles.size()), m.a.size() - 1) << m.name;
    // And the roots the polynomials were built from, as far as the double coefficients determine them.
    const double tol = std::string(m.name) == "clustered" ? 1e-4 : 1e-8;
    auto as_vector = [](std::vector<cd>& v) { return Eigen::Map<Eigen::VectorXcd>(v.data(), static_cast<Eigen::Index>(v.size())); };
    if (m.zeros.size() > 0) {
      EXPECT_TRUE(testing::same_roots(as_vector(zeros), m.zeros, tol)) << m.name;
    }
    if (m.poles.size() > 0) {
      EXPECT_TRUE(testing::same_roots(as_vector(poles), m.poles, tol)) << m.name;
    }
    // Multiplied out again: the polynomials.
    const Eigen::VectorXd num = s.numerator(), den = s.denominator();
    ASSERT_GE(num.size(), m.b.size());
    ASSERT_GE(den.size(), m.a.size());
    EXPECT_LT((num.head(m.b.size()) - m.b).cwiseAbs().maxCoeff(), 1e-12 * m.b.cwiseAbs().maxCoeff()) << m.name;
    EXPECT_LT((den.head(m.a.size()) - m.a).cwiseAbs().maxCoeff(), 1e-12 * m.a.cwiseAbs().maxCoeff()) << m.name;
    // The padding of first-order sections multiplies out to exact zeros.
    EXPECT_TRUE(num.tail(num.size() - m.b.size()).isZero(0.0)) << m.name;
    EXPECT_TRUE(den.tail(den.size() - m.a.size()).isZero(0.0)) << m.name;
  }
}

TEST(Sos, FilteringAgreesWithTheDirectFormInQuadruplePrecision) {
  const Eigen::VectorXd x = test_input(20000);
  for (const Model& m : all_models()) {
    const SosFilter s = sos_from_polynomials(m.b, m.a, kT);
    const Eigen::VectorXd truth = filter_quad(m.b, m.a, x);
    const Eigen::VectorXd y = sos_filter(s, x);
    const double scale = truth.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    const double error = (y - truth).cwiseAbs().maxCoeff() / scale;
    EXPECT_LT(error, 1e-11) << m.name;
    // For comparison: the direct form in double (what DeltaFModel::apply runs).
    const Eigen::VectorXd b = m.b, a = m.a;
    const Eigen::Index L = std::max(b.size(), a.size());
    Eigen::VectorXd num = Eigen::VectorXd::Zero(L), den = Eigen::VectorXd::Zero(L);
    num.head(b.size()) = b;
    den.head(a.size()) = a;
    const Eigen::VectorXd direct_double = filter_causal(TransferFunction::discrete(num, den, kT), Signal(x, kT)).channel(0);
    const double direct_error = (direct_double - truth).cwiseAbs().maxCoeff() / scale;
    std::cout << "[ measured ] " << m.name << ": max |y − y_quad| / max|y_quad|: sections " << error << ", direct form in double "
              << direct_error << "\n";
  }
}

TEST(Sos, PairsEachPoleWithTheNearestZeroConjugatesTogetherMostResonantLast) {
  // Poles 0.9∠±0.3 (nearest the circle), −0.6, 0.2, 0.5∠±1.2; zeros 0.95∠±0.31, −0.5, 0.4, 0.7∠±2.5.
  const Eigen::VectorXcd poles = pairs_and_reals({{0.9, 0.3}, {0.5, 1.2}}, {-0.6, 0.2});
  const Eigen::VectorXcd zeros = pairs_and_reals({{0.95, 0.31}, {0.7, 2.5}}, {-0.5, 0.4});
  const SosFilter s = sos_from_roots(zeros, poles, 2.0, 0, kT);
  ASSERT_EQ(s.sections.size(), 3u);
  auto pair = [](double r, double angle) { return std::pair{-2.0 * r * std::cos(angle), r * r}; };
  // Order 'up': 0.5∠1.2 (|1 − |p|| = 0.5) with 0.7∠2.5; then −0.6, 0.2 (0.4) with −0.5, 0.4; then
  // 0.9∠0.3 (0.1) with 0.95∠0.31.
  const auto [a1_0, a2_0] = pair(0.5, 1.2);
  const auto [b1_0, b2_0] = pair(0.7, 2.5);
  const auto [a1_2, a2_2] = pair(0.9, 0.3);
  const auto [b1_2, b2_2] = pair(0.95, 0.31);
  const double expected[3][4] = {{b1_0, b2_0, a1_0, a2_0}, {-(-0.5 + 0.4), -0.5 * 0.4, -(-0.6 + 0.2), -0.6 * 0.2}, {b1_2, b2_2, a1_2, a2_2}};
  for (int i = 0; i < 3; ++i) {
    const SecondOrderSection& q = s.sections[static_cast<std::size_t>(i)];
    EXPECT_NEAR(q.b1, expected[i][0], 1e-12) << "section " << i;
    EXPECT_NEAR(q.b2, expected[i][1], 1e-12) << "section " << i;
    EXPECT_NEAR(q.a1, expected[i][2], 1e-12) << "section " << i;
    EXPECT_NEAR(q.a2, expected[i][3], 1e-12) << "section " << i;
  }
  // MATLAB's layout.
  const Eigen::MatrixXd sos = s.matrix();
  ASSERT_EQ(sos.rows(), 3);
  ASSERT_EQ(sos.cols(), 6);
  EXPECT_EQ(sos(1, 0), 1.0);
  EXPECT_EQ(sos(1, 3), 1.0);
  EXPECT_NEAR(sos(1, 4), 0.4, 1e-15);
}

TEST(Sos, FromZpkTakesTheRelativeDegreeAsDelayAndDropsRootsAtTheOrigin) {
  // G(z) = 0.5 (z − 0.3) z / ((z − 0.8)(z² − z + 0.5) z²): relative degree 3.
  Eigen::VectorXcd zeros(2), poles(5);
  zeros << 0.3, 0.0;
  poles << 0.8, cd(0.5, 0.5), cd(0.5, -0.5), 0.0, 0.0;
  const Zpk g(zeros, poles, 0.5, TimeBase::discrete(kT));
  const SosFilter s = sos_from_zpk(g);
  EXPECT_EQ(s.delay, 3);
  EXPECT_EQ(s.sections.size(), 2u);
  const Eigen::VectorXd f = frequencies();
  const Eigen::VectorXcd h = s.frequency_response(f), truth = g.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) ASSERT_LT(std::abs(h(i) - truth(i)), 1e-13 * std::abs(truth(i))) << f(i);
  // Its impulse response starts after the delay with the gain.
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(8);
  impulse(0) = 1.0;
  const Eigen::VectorXd y = sos_filter(s, impulse);
  EXPECT_EQ(y.head(3), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(y(3), 0.5);
  const Zpk improper(Eigen::VectorXcd::Constant(2, 0.5), Eigen::VectorXcd::Constant(1, 0.1), 1.0, TimeBase::discrete(kT));
  EXPECT_TRUE(throws_invalid([&] { sos_from_zpk(improper); }, "causal", "not causal"));
}

TEST(Sos, LeadingZerosAreADelayAndAPureFirHasNoPoles) {
  // b = z^{-2} (1 + 0.5 z^{-1}), a = 1: y(k) = x(k − 2) + 0.5 x(k − 3).
  const SosFilter s = sos_from_polynomials(Eigen::Vector4d(0.0, 0.0, 1.0, 0.5), Eigen::VectorXd::Ones(1), kT);
  EXPECT_EQ(s.delay, 2);
  ASSERT_EQ(s.sections.size(), 1u);
  EXPECT_EQ(s.sections[0].a1, 0.0);
  EXPECT_EQ(s.sections[0].a2, 0.0);
  Eigen::VectorXd x(6);
  x << 1, 2, 3, 0, 0, 0;
  Eigen::VectorXd expected(6);
  expected << 0, 0, 1, 2.5, 4, 1.5;
  EXPECT_LT((sos_filter(s, x) - expected).cwiseAbs().maxCoeff(), 1e-15);
  // All-zero numerator: a zero filter.
  const SosFilter zero = sos_from_polynomials(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, -0.5), kT);
  EXPECT_EQ(zero.gain, 0.0);
  EXPECT_EQ(sos_filter(zero, x), Eigen::VectorXd::Zero(6));
}

TEST(Sos, StabilityIsPerSection) {
  EXPECT_TRUE(sos_from_polynomials(Eigen::VectorXd::Ones(1), Eigen::Vector3d(1.0, -1.8, 0.81), kT).is_stable());   // 0.9 double
  EXPECT_FALSE(sos_from_polynomials(Eigen::VectorXd::Ones(1), Eigen::Vector3d(1.0, -2.0, 1.0), kT).is_stable());   // 1 double
  EXPECT_FALSE(sos_from_polynomials(Eigen::VectorXd::Ones(1), Eigen::Vector2d(1.0, 1.01), kT).is_stable());        // −1.01
  EXPECT_TRUE(throws_invalid([&] { sos_from_polynomials(Eigen::VectorXd::Ones(1), Eigen::Vector2d(0.0, 1.0), kT); }, "a"));
  EXPECT_TRUE(throws_invalid([&] { sos_from_polynomials(Eigen::Vector2d(1.0, std::nan("")), Eigen::VectorXd::Ones(1), kT); }, "b"));
}

}  // namespace
}  // namespace fftune
