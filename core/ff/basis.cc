#include "core/ff/basis.h"

#include <algorithm>
#include <set>

#include "core/common/checks.h"
#include "core/lti/conversions.h"
#include "core/lti/transfer_function.h"

namespace fftune {

std::string to_string(BasisTerm term) {
  switch (term) {
    case BasisTerm::kPosition: return "position";
    case BasisTerm::kVelocity: return "velocity";
    case BasisTerm::kAcceleration: return "acceleration";
    case BasisTerm::kJerk: return "jerk";
    case BasisTerm::kSnap: return "snap";
  }
  return "?";
}

BasisTerm basis_term_from_string(const std::string& name, const std::string& field) {
  for (BasisTerm t : {BasisTerm::kPosition, BasisTerm::kVelocity, BasisTerm::kAcceleration, BasisTerm::kJerk, BasisTerm::kSnap})
    if (to_string(t) == name) return t;
  throw InvalidArgument(field, "expected position, velocity, acceleration, jerk or snap, got '" + name + "'");
}

std::string to_string(BasisAlignment alignment) {
  return alignment == BasisAlignment::kPlanned ? "planned" : "backward_difference";
}

std::string coefficient_unit(BasisTerm term, const std::string& input_unit, const std::string& output_unit) {
  const int order = static_cast<int>(term);
  if (order == 0) return input_unit + "/" + output_unit;
  static const char* const kSeconds[] = {"", "s", "s²", "s³", "s⁴"};
  const std::string seconds = order < 5 ? kSeconds[order] : "s^" + std::to_string(order);
  return input_unit + " " + seconds + "/" + output_unit;
}

void validate(const BasisSpec& spec, const std::string& field) {
  FFTUNE_CHECK_ARG(!spec.terms.empty(), field, "the basis has no terms");
  std::set<BasisTerm> seen;
  for (BasisTerm t : spec.terms)
    FFTUNE_CHECK_ARG(seen.insert(t).second, field, "term '" + to_string(t) + "' appears twice");
}

Eigen::MatrixXd basis_regressor(const Reference& reference, const BasisSpec& spec, Eigen::Index channel) {
  validate(spec, "basis");
  FFTUNE_CHECK_ARG(channel >= 0 && channel < reference.channels(), "channel",
                   "channel " + std::to_string(channel) + " of a " + std::to_string(reference.channels()) +
                       "-channel reference");
  const Eigen::Index N = reference.length();
  Eigen::MatrixXd A(N, static_cast<Eigen::Index>(spec.terms.size()));
  for (std::size_t c = 0; c < spec.terms.size(); ++c) {
    const int order = static_cast<int>(spec.terms[c]);
    const Eigen::VectorXd d = reference.derivative(order).channel(channel);
    auto col = A.col(static_cast<Eigen::Index>(c));
    if (spec.alignment == BasisAlignment::kPlanned) {
      col = d;
    } else {
      // ψ_i(z^{-1}) r = z^{-i} d^{(i)}: delayed by `order` samples, zero before the start.
      col.setZero();
      if (N > order) col.tail(N - order) = d.head(N - order);
    }
  }
  return A;
}

Eigen::MatrixXd backward_difference_basis(const Eigen::Ref<const Eigen::VectorXd>& w, const std::vector<BasisTerm>& terms,
                                          double sample_time_s) {
  require_positive(sample_time_s, "sample_time_s");
  require_finite(w, "signal");
  const Eigen::Index N = w.size();
  // Repeated backward differences D^k w, k = 0 … 4, with w[k < 0] = 0.
  std::vector<Eigen::VectorXd> diffs{w};
  for (int k = 1; k <= 4; ++k) {
    const Eigen::VectorXd& prev = diffs.back();
    Eigen::VectorXd next(N);
    for (Eigen::Index i = 0; i < N; ++i) next(i) = (prev(i) - (i > 0 ? prev(i - 1) : 0.0)) / sample_time_s;
    diffs.push_back(std::move(next));
  }
  Eigen::MatrixXd out(N, static_cast<Eigen::Index>(terms.size()));
  for (std::size_t c = 0; c < terms.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = diffs[static_cast<std::size_t>(terms[c])];
  return out;
}

StateSpace basis_system(const std::vector<BasisTerm>& terms, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                        double sample_time_s) {
  require_positive(sample_time_s, "sample_time_s");
  FFTUNE_CHECK_ARG(coefficients.size() == static_cast<Eigen::Index>(terms.size()), "coefficients",
                   "expected " + std::to_string(terms.size()) + " coefficients, got " + std::to_string(coefficients.size()));
  require_finite(coefficients, "coefficients");
  // c(z^{-1}) = Σ θ_t ((1 − z^{-1})/T)^t, coefficients of z^0, z^{-1}, … z^{-4}.
  Eigen::VectorXd c = Eigen::VectorXd::Zero(5);
  for (std::size_t k = 0; k < terms.size(); ++k) {
    const int order = static_cast<int>(terms[k]);
    Eigen::VectorXd binomial = Eigen::VectorXd::Zero(5);
    binomial(0) = 1.0;
    for (int o = 0; o < order; ++o)
      for (int i = o + 1; i >= 1; --i) binomial(i) -= binomial(i - 1);
    c += coefficients(static_cast<Eigen::Index>(k)) * binomial / std::pow(sample_time_s, order);
  }
  if (c.cwiseAbs().maxCoeff() == 0.0) return StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), TimeBase::discrete(sample_time_s));
  // C(z) = (c0 z^q + c1 z^{q−1} + … + c_q) / z^q with q the last non-zero coefficient, so the
  // realization has no pole-zero cancellations at the origin.
  Eigen::Index q = 4;
  while (q > 0 && c(q) == 0.0) --q;
  Eigen::VectorXd den = Eigen::VectorXd::Zero(q + 1);
  den(0) = 1.0;
  return to_state_space(TransferFunction::discrete(c.head(q + 1), den, sample_time_s));
}

}  // namespace fftune
