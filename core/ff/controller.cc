#include "core/ff/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/checks.h"
#include "core/common/error.h"

namespace fftune {

namespace {

// ((e^{jωT} − 1)/T)^order (planned, forward differences) or ((1 − e^{−jωT})/T)^order (ψ).
std::complex<double> difference_response(double f_hz, double T, int order, BasisAlignment alignment) {
  const std::complex<double> z = std::polar(1.0, 2.0 * std::numbers::pi * f_hz * T);
  const std::complex<double> d = alignment == BasisAlignment::kPlanned ? (z - 1.0) / T : (1.0 - 1.0 / z) / T;
  return std::pow(d, order);
}

void check_coefficients(const BasisSpec& spec, const Eigen::Ref<const Eigen::VectorXd>& coefficients) {
  validate(spec, "terms");
  FFTUNE_CHECK_ARG(coefficients.size() == static_cast<Eigen::Index>(spec.terms.size()), "coefficients",
                   "expected " + std::to_string(spec.terms.size()) + " coefficients (one per term), got " +
                       std::to_string(coefficients.size()));
  require_finite(coefficients, "coefficients");
}

}  // namespace

FeedforwardController FeedforwardController::basis(const BasisSpec& spec, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                                   double sample_time_s) {
  require_positive(sample_time_s, "sample_time_s");
  check_coefficients(spec, coefficients);
  FeedforwardController c(spec.alignment == BasisAlignment::kPlanned ? "basis" : "iv_basis", sample_time_s);
  c.spec_ = spec;
  c.coefficients_ = coefficients;
  return c;
}

FeedforwardController FeedforwardController::basis_deltaf(const BasisSpec& spec, const Eigen::Ref<const Eigen::VectorXd>& coefficients,
                                                          DeltaFModel deltaf) {
  FFTUNE_CHECK_ARG(spec.alignment == BasisAlignment::kPlanned, "terms", "ΔF extends the planned-derivative basis (seed 000)");
  FeedforwardController c = basis(spec, coefficients, deltaf.sample_time_s);
  FFTUNE_CHECK_ARG(deltaf.is_stable(), "deltaf", "ΔF has a pole on or outside the unit circle: it would run away");
  c.kind_ = "basis+deltaf";
  c.deltaf_ = std::move(deltaf);
  return c;
}

FeedforwardController FeedforwardController::iv_basis(const std::vector<BasisTerm>& terms, const Eigen::Ref<const Eigen::VectorXd>& theta,
                                                      double sample_time_s) {
  return basis(BasisSpec{terms, BasisAlignment::kBackwardDifference}, theta, sample_time_s);
}

FeedforwardController FeedforwardController::mdi(MdiController controller) {
  const double T = controller.model.g0.time_base().sample_time_s();
  require_finite(controller.theta, "theta");
  FFTUNE_CHECK_ARG(controller.theta.size() >= 1, "theta", "the FIR part has no taps");
  FeedforwardController c("mdi", T);
  c.mdi_ = std::move(controller);
  return c;
}

FeedforwardController FeedforwardController::model_inverse(const std::string& kind, PreviewFilter filter) {
  FFTUNE_CHECK_ARG(kind == "zpetc" || kind == "zmetc" || kind == "nmpzitc", "kind",
                   "expected zpetc, zmetc or nmpzitc, got '" + kind + "'");
  FeedforwardController c(kind, filter.causal().time_base().sample_time_s());
  c.inverse_ = std::move(filter);
  return c;
}

FeedforwardController FeedforwardController::ilc_signal(Signal u_ff) {
  FFTUNE_CHECK_ARG(u_ff.channels() == 1, "signal", "a SISO feedforward signal has one channel, got " + std::to_string(u_ff.channels()));
  require_finite(u_ff.samples(), "signal");
  FeedforwardController c("ilc_signal", u_ff.sample_time_s());
  c.signal_ = std::move(u_ff);
  return c;
}

Signal FeedforwardController::feedforward(const Reference& reference) const {
  require_sample_time(reference.position, sample_time_s_, "reference");
  FFTUNE_CHECK_ARG(reference.channels() == 1, "reference",
                   "feedforward controllers are SISO; the reference has " + std::to_string(reference.channels()) + " channels");
  const Eigen::Index N = reference.length();
  if (kind_ == "ilc_signal") {
    FFTUNE_CHECK_ARG(signal_->length() == N, "reference",
                     "an ILC signal applies only to the reference it was learned on (" + std::to_string(signal_->length()) +
                         " samples); this reference has " + std::to_string(N));
    return *signal_;
  }
  if (mdi_) return mdi_->feedforward(reference.position);
  // A reference is at rest after its end (trajectory/reference.h): held, not stepped to zero.
  if (inverse_) return inverse_->apply(reference.position, SignalExtension::kHoldLast);
  Eigen::VectorXd u = basis_regressor(reference, spec_, 0) * coefficients_;
  if (deltaf_) {
    // ΔF's z^d (d > 0) runs on over the last d samples on the planned derivative held after the
    // end, as the streaming form does (core/ff/streaming_form.h), not on zeros.
    const Signal& x = reference.derivative(deltaf_->input == DeltaFInput::kSnap ? 4 : 2);
    const Eigen::Index ahead = std::max(0, deltaf_->d);
    Eigen::VectorXd held(N + ahead);
    held.head(N) = x.channel(0);
    if (ahead > 0) held.tail(ahead).setConstant(N > 0 ? x.channel(0)(N - 1) : 0.0);
    u += deltaf_->apply(Signal(held, sample_time_s_)).channel(0).head(N);
  }
  return Signal(u, sample_time_s_);
}

Eigen::VectorXcd FeedforwardController::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  FFTUNE_CHECK_ARG(has_frequency_response(), "kind", "an ILC signal is not an operator on the reference: it has no frequency response");
  if (mdi_) return mdi_->frequency_response(frequencies_hz);
  if (inverse_) return inverse_->frequency_response(frequencies_hz);
  Eigen::VectorXcd h = Eigen::VectorXcd::Zero(frequencies_hz.size());
  for (Eigen::Index i = 0; i < frequencies_hz.size(); ++i)
    for (std::size_t t = 0; t < spec_.terms.size(); ++t)
      h(i) += coefficients_(static_cast<Eigen::Index>(t)) *
              difference_response(frequencies_hz(i), sample_time_s_, static_cast<int>(spec_.terms[t]), spec_.alignment);
  if (deltaf_) {
    const int order = deltaf_->input == DeltaFInput::kSnap ? 4 : 2;
    const Eigen::VectorXcd g = deltaf_->frequency_response(frequencies_hz);
    for (Eigen::Index i = 0; i < h.size(); ++i)
      h(i) += g(i) * difference_response(frequencies_hz(i), sample_time_s_, order, BasisAlignment::kPlanned);
  }
  return h;
}

}  // namespace fftune
