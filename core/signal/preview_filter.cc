#include "core/signal/preview_filter.h"

#include <limits>
#include <numbers>

#include "core/common/error.h"
#include "core/lti/conversions.h"
#include "core/signal/filter.h"

namespace fftune {

PreviewFilter::PreviewFilter(Zpk causal, int preview_steps)
    : causal_(std::move(causal)), preview_steps_(preview_steps), realization_(to_state_space(causal_)), from_zpk_(true),
      stable_(causal_.is_stable()) {
  FFTUNE_CHECK_ARG(causal_.time_base().is_discrete(), "causal", "a preview filter is discrete-time");
  FFTUNE_CHECK_ARG(preview_steps >= 0, "preview_steps", "must be >= 0, got " + std::to_string(preview_steps));
}

namespace {

const StateSpace& checked(const StateSpace& g) {
  FFTUNE_CHECK_ARG(g.time_base().is_discrete(), "causal", "a preview filter is discrete-time");
  FFTUNE_CHECK_ARG(g.is_siso(), "causal", "a preview filter is SISO (one per channel)");
  return g;
}

}  // namespace

PreviewFilter::PreviewFilter(StateSpace causal, int preview_steps)
    : causal_(Eigen::VectorXcd(0), Eigen::VectorXcd(0), 1.0, checked(causal).time_base()),
      preview_steps_(preview_steps),
      realization_(std::move(causal)),
      from_zpk_(false),
      stable_(realization_.is_stable()) {
  FFTUNE_CHECK_ARG(preview_steps >= 0, "preview_steps", "must be >= 0, got " + std::to_string(preview_steps));
  try {
    FactoredForm form = factored_form(realization_);
    causal_ = std::move(form.zpk);
    factored_form_error_ = form.relative_error;
  } catch (const NumericalFailure&) {  // an eigen solve of the display form; the filter does not need it
    factored_form_error_ = std::numeric_limits<double>::infinity();
  }
}

Eigen::VectorXcd PreviewFilter::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  Eigen::VectorXcd response = from_zpk_ ? causal_.frequency_response(frequencies_hz) : realization_.frequency_response_siso(frequencies_hz);
  const double T = causal_.time_base().sample_time_s();
  for (Eigen::Index i = 0; i < response.size(); ++i) {
    response(i) *= std::polar(1.0, 2.0 * std::numbers::pi * frequencies_hz(i) * T * preview_steps_);
  }
  return response;
}

Signal PreviewFilter::apply(const Signal& u, SignalExtension extension) const {
  const Eigen::Index N = u.length();
  const Eigen::Index p = extension == SignalExtension::kHoldLast && N > 0 ? preview_steps_ : 0;
  Eigen::MatrixXd extended(N + p, u.channels());
  extended.topRows(N) = u.samples();
  if (p > 0) extended.bottomRows(p) = u.samples().row(N - 1).replicate(p, 1);
  Eigen::MatrixXd out(N + p, u.channels());
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    const Signal one(extended.col(c), u.sample_time_s());
    out.col(c) = filter_causal(realization_, one).samples().col(0);
  }
  if (p > 0) return Signal(out.bottomRows(N), u.sample_time_s());  // the shift by p, nothing beyond needed
  return shift_forward(Signal(std::move(out), u.sample_time_s()), preview_steps_);
}

}  // namespace fftune
