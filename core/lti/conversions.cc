#include "core/lti/conversions.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/common/error.h"
#include "core/common/format.h"
#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"
#include "core/lti/transmission_zeros.h"

namespace fftune {
namespace {

/// Realizes a proper SISO section num/den (den monic of degree n, num of degree <= n) in
/// controllable canonical form.
StateSpace companion(const Eigen::VectorXd& num_in, const Eigen::VectorXd& den_in, const TimeBase& time_base) {
  const double lead = den_in(0);
  const Eigen::VectorXd den = den_in / lead;
  const Eigen::Index n = den.size() - 1;
  Eigen::VectorXd num = Eigen::VectorXd::Zero(n + 1);
  num.tail(num_in.size()) = num_in / lead;
  const double d = num(0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 1);
  Eigen::MatrixXd C(1, n);
  if (n > 0) {
    A.row(0) = -den.tail(n).transpose();
    if (n > 1) A.block(1, 0, n - 1, n - 1).setIdentity();
    B(0, 0) = 1.0;
    C.row(0) = (num.tail(n) - d * den.tail(n)).transpose();
  }
  Eigen::MatrixXd D(1, 1);
  D(0, 0) = d;
  return StateSpace(A, B, C, D, time_base);
}

}  // namespace

StateSpace balance(const StateSpace& ss) {
  const int n = ss.states();
  if (n == 0) return ss;
  Eigen::MatrixXd A = ss.A();
  Eigen::MatrixXd B = ss.B();
  Eigen::MatrixXd C = ss.C();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  constexpr double kRadix = 2.0;
  bool converged = false;
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (int i = 0; i < n; ++i) {
      // Column i norm (of A and C) vs row i norm (of A and B), excluding the diagonal.
      double col = C.col(i).cwiseAbs().sum();
      double row = B.row(i).cwiseAbs().sum();
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        col += std::abs(A(j, i));
        row += std::abs(A(i, j));
      }
      if (col == 0.0 || row == 0.0) continue;
      double f = 1.0;
      const double sum = col + row;
      while (col < row / kRadix) {
        col *= kRadix;
        row /= kRadix;
        f *= kRadix;
      }
      while (col >= row * kRadix) {
        col /= kRadix;
        row *= kRadix;
        f /= kRadix;
      }
      if ((col + row) < 0.95 * sum) {
        converged = false;
        // x = T x̃ with T = diag(scale): A ← T^{-1} A T scales row i by 1/f and column i by f.
        scale(i) *= f;
        A.row(i) /= f;
        B.row(i) /= f;
        A.col(i) *= f;
        C.col(i) *= f;
      }
    }
  }
  return StateSpace(A, B, C, ss.D(), ss.time_base());
}

StateSpace to_state_space(const TransferFunction& tf) {
  FFTUNE_CHECK_ARG(tf.input_delay_s() == 0.0, "input_delay_s",
                   "a delayed transfer function has no finite state-space form; approximate the delay first");
  FFTUNE_CHECK_ARG(tf.relative_degree() >= 0, "num",
                   "improper transfer function (numerator degree " + std::to_string(poly_degree(tf.num())) +
                       " > denominator degree " + std::to_string(poly_degree(tf.den())) + ") has no state-space form");
  return balance(companion(tf.num(), tf.den(), tf.time_base()));
}

StateSpace to_state_space(const Zpk& zpk) {
  const Eigen::Index nz = zpk.zeros().size();
  const Eigen::Index np = zpk.poles().size();
  FFTUNE_CHECK_ARG(nz <= np, "zeros",
                   "improper: " + std::to_string(nz) + " zeros but only " + std::to_string(np) + " poles");
  const TimeBase tb = zpk.time_base();
  // Pole sections: complex pairs, and real poles paired two by two (sorted, adjacent), with at
  // most one first-order section left. Zero factors go to the section whose poles are nearest:
  // complex pairs first (there are never more of them than second-order sections, since
  // #zeros <= #poles), then real zeros into the remaining capacity. Each section is proper.
  struct Section {
    Eigen::VectorXd den;
    Eigen::VectorXd num = Eigen::VectorXd::Ones(1);
    std::complex<double> root;
    Eigen::Index capacity;
  };
  std::vector<Section> sections;
  std::vector<double> real_poles;
  const Eigen::VectorXcd& p = zpk.poles();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (p(i).imag() == 0.0) {
      real_poles.push_back(p(i).real());
    } else if (p(i).imag() > 0.0) {
      sections.push_back({(Eigen::VectorXd(3) << 1.0, -2.0 * p(i).real(), std::norm(p(i))).finished(),
                          Eigen::VectorXd::Ones(1), p(i), 2});
    }
  }
  std::sort(real_poles.begin(), real_poles.end());
  for (std::size_t i = 0; i + 1 < real_poles.size(); i += 2) {
    const double a = real_poles[i];
    const double b = real_poles[i + 1];
    sections.push_back({(Eigen::VectorXd(3) << 1.0, -(a + b), a * b).finished(), Eigen::VectorXd::Ones(1),
                        std::complex<double>(0.5 * (a + b), 0.0), 2});
  }
  if (real_poles.size() % 2 == 1) {
    const double a = real_poles.back();
    sections.push_back({(Eigen::VectorXd(2) << 1.0, -a).finished(), Eigen::VectorXd::Ones(1), a, 1});
  }
  const Eigen::VectorXcd& z = zpk.zeros();
  auto place = [&sections](const Eigen::VectorXd& factor, std::complex<double> root) {
    const Eigen::Index degree = factor.size() - 1;
    std::size_t best = sections.size();
    double best_distance = 0.0;
    for (std::size_t j = 0; j < sections.size(); ++j) {
      if (sections[j].capacity < degree) continue;
      const double distance = std::abs(sections[j].root - root);
      if (best == sections.size() || distance < best_distance) {
        best = j;
        best_distance = distance;
      }
    }
    // Cannot fail: see the counting argument above.
    sections[best].num = poly_multiply(sections[best].num, factor);
    sections[best].capacity -= degree;
  };
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (z(i).imag() > 0.0) place((Eigen::VectorXd(3) << 1.0, -2.0 * z(i).real(), std::norm(z(i))).finished(), z(i));
  }
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (z(i).imag() == 0.0) place((Eigen::VectorXd(2) << 1.0, -z(i).real()).finished(), z(i));
  }
  StateSpace result = StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, zpk.gain()), tb);
  for (const Section& section : sections) result = series(result, companion(section.num, section.den, tb));
  return balance(result);
}

Zpk to_zpk(const TransferFunction& tf) {
  FFTUNE_CHECK_ARG(tf.input_delay_s() == 0.0, "input_delay_s", "a delayed transfer function has no rational zpk form");
  const Eigen::VectorXd num = poly_trim(tf.num());
  const double gain = num(0) / tf.den()(0);
  if (gain == 0.0) return Zpk(Eigen::VectorXcd(0), tf.poles(), 0.0, tf.time_base());
  return Zpk(tf.zeros(), tf.poles(), gain, tf.time_base());
}

namespace {

/// Frequencies (Hz) at which to_zpk compares the factored form with the state space: 16 points
/// across (0, Nyquist) off both ends (poles at z = ±1 are common), or, in continuous time, a
/// log grid over four decades around the geometric mean of the nonzero pole magnitudes.
Eigen::VectorXd check_frequencies(const StateSpace& ss, const Eigen::VectorXcd& poles) {
  constexpr int kPoints = 16;
  Eigen::VectorXd f(kPoints);
  if (ss.time_base().is_discrete()) {
    const double nyquist = 0.5 / ss.time_base().sample_time_s();
    for (int k = 0; k < kPoints; ++k) f(k) = nyquist * (k + 0.5) / kPoints;
    return f;
  }
  double log_sum = 0.0;
  int counted = 0;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (std::abs(poles(i)) > 0.0) {
      log_sum += std::log(std::abs(poles(i)));
      ++counted;
    }
  }
  const double center_rad_s = counted > 0 ? std::exp(log_sum / counted) : 1.0;
  for (int k = 0; k < kPoints; ++k) f(k) = center_rad_s * std::pow(10.0, -2.0 + 4.0 * k / (kPoints - 1)) / (2.0 * std::numbers::pi);
  return f;
}

}  // namespace

namespace {

/// factored_form of a system without a structural delay (see to_zpk(StateSpace)).
FactoredForm undelayed_form(const StateSpace& ss) {
  const Eigen::VectorXcd poles = ss.poles();
  const int r = ss.relative_degree();
  if (r < 0) return {Zpk(Eigen::VectorXcd(0), poles, 0.0, ss.time_base()), 0.0, 0.0, true, ""};  // zero system
  // A nonzero system of n states has r ≤ n; r = n + 1 means every Markov parameter up to n was
  // judged a rounding residue (fuzz/regressions/model_json/tf_pade_relative_degree_above_order.json).
  if (r > ss.states()) {
    return {Zpk(Eigen::VectorXcd(0), poles, 0.0, ss.time_base()), std::numeric_limits<double>::infinity(), 0.0, false,
            "the relative degree of the model cannot be determined (its first " + std::to_string(ss.states()) +
                " Markov parameters are all at the rounding level of A^k B)"};
  }
  const double gain = ss.markov_parameter(r)(0, 0);
  Eigen::VectorXcd zeros(0);
  std::string zeros_failed;
  try {
    zeros = transmission_zeros(ss);
    const Eigen::Index expected = ss.states() - r;
    // More finite zeros than n − r: the extra ones are numerically finite images of infinite zeros.
    if (zeros.size() > expected) zeros = smallest_conjugate_closed(zeros, expected);
  } catch (const NumericalFailure& e) {  // the display shows the poles and the gain, and says why
    zeros = Eigen::VectorXcd(0);
    zeros_failed = e.what();
  } catch (const InvalidArgument& e) {
    // QZ's finite values not closed under conjugation (smallest_conjugate_closed): computed here,
    // not given, so a failure of the factored form like the one above, not a bad input.
    zeros = Eigen::VectorXcd(0);
    zeros_failed = "the computed zeros do not come in conjugate pairs (" + e.reason() + ")";
  }
  FactoredForm out{Zpk(zeros, poles, gain, ss.time_base()), 0.0, 0.0, true, ""};
  // The relative degree (first Markov parameter above rounding) and the finite zeros (QZ) can
  // both be wrong for a badly scaled system — e.g. a pole far outside the unit circle behind a
  // delay, where C A^{k−1} B of the true zero coefficients is a residue against the norm of
  // A^{k−1} B. The factored form must reproduce the state space's own frequency response (a
  // well-conditioned solve per frequency); where it does not, there is no reliable zpk form.
  const Eigen::VectorXd f = check_frequencies(ss, poles);
  const Eigen::VectorXcd reference = ss.frequency_response_siso(f);
  const Eigen::VectorXcd factored = out.zpk.frequency_response(f);
  const double scale = reference.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < f.size(); ++k) {
    const double size = std::abs(reference(k));
    if (!std::isfinite(size) || size <= 1e-12 * scale) continue;  // at a pole, or a zero on the grid
    const double error = std::abs(factored(k) - reference(k)) / size;
    if (!(error <= out.relative_error)) {  // NaN counts as the worst
      out.relative_error = std::isnan(error) ? std::numeric_limits<double>::infinity() : error;
      out.worst_frequency_hz = f(k);
    }
  }
  if (!zeros_failed.empty()) {
    out.verified = false;
    out.problem = zeros_failed;
  } else if (!(out.relative_error <= kZpkCheckTolerance)) {
    out.verified = false;
    out.problem = "the factored (zpk) form does not reproduce the state-space model: relative error " +
                  format_number(out.relative_error) + " at " + format_number(out.worst_frequency_hz) +
                  " Hz (the model is too badly scaled for its zeros and gain to be computed)";
  }
  return out;
}

}  // namespace

FactoredForm factored_form(const StateSpace& ss) {
  FFTUNE_CHECK_ARG(ss.is_siso(), "system", "a factored (zpk) form needs a SISO system");
  if (!ss.time_base().is_discrete()) return undelayed_form(ss);
  // z^{-k} · rest: the k poles at z = 0 exactly, rest's own factored form (lti/delay.h).
  const DelayFactor delay = factor_delay(ss);
  FactoredForm rest = undelayed_form(delay.rest);
  if (delay.samples == 0) return rest;
  Eigen::VectorXcd poles(rest.zpk.poles().size() + delay.samples);
  poles << rest.zpk.poles(), Eigen::VectorXcd::Zero(delay.samples);
  rest.zpk = Zpk(rest.zpk.zeros(), poles, rest.zpk.gain(), ss.time_base());
  return rest;
}

Zpk to_zpk(const StateSpace& ss) {
  FFTUNE_CHECK_ARG(ss.is_siso(), "system", "to_zpk needs a SISO system");
  FactoredForm form = factored_form(ss);
  if (!form.verified) throw NumericalFailure(form.problem);
  return std::move(form.zpk);
}

TransferFunction to_transfer_function(const Zpk& zpk) {
  const Eigen::VectorXd num = zpk.gain() * poly_from_roots(zpk.zeros());
  const Eigen::VectorXd den = poly_from_roots(zpk.poles());
  return TransferFunction(num, den, zpk.time_base());
}

TransferFunction to_transfer_function(const StateSpace& ss) {
  FFTUNE_CHECK_ARG(ss.is_siso(), "system", "to_transfer_function needs a SISO system");
  const double d = ss.D()(0, 0);
  if (ss.states() == 0) return TransferFunction(Eigen::VectorXd::Constant(1, d), Eigen::VectorXd::Ones(1), ss.time_base());
  auto charpoly = [](const Eigen::MatrixXd& M) {
    Eigen::EigenSolver<Eigen::MatrixXd> solver(M, false);
    if (solver.info() != Eigen::Success) throw NumericalFailure("eigenvalues did not converge");
    return poly_from_roots(solver.eigenvalues());
  };
  const Eigen::VectorXd den = charpoly(ss.A());
  const Eigen::VectorXd with_feedback = charpoly(ss.A() - ss.B() * ss.C());
  Eigen::VectorXd num = with_feedback - den + d * den;
  // The leading coefficient cancels exactly in theory; clean the rounding residue.
  num(0) = d;
  return TransferFunction(num, den, ss.time_base());
}

}  // namespace fftune
