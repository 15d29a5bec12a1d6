#include "core/signal/preview_filter.h"

#include <numbers>

#include "core/common/error.h"
#include "core/lti/conversions.h"
#include "core/signal/filter.h"

namespace fftune {

PreviewFilter::PreviewFilter(Zpk causal, int preview_steps)
    : causal_(std::move(causal)), preview_steps_(preview_steps), realization_(to_state_space(causal_)) {
  FFTUNE_CHECK_ARG(causal_.time_base().is_discrete(), "causal", "a preview filter is discrete-time");
  FFTUNE_CHECK_ARG(preview_steps >= 0, "preview_steps", "must be >= 0, got " + std::to_string(preview_steps));
}

Eigen::VectorXcd PreviewFilter::frequency_response(const Eigen::Ref<const Eigen::VectorXd>& frequencies_hz) const {
  Eigen::VectorXcd response = causal_.frequency_response(frequencies_hz);
  const double T = causal_.time_base().sample_time_s();
  for (Eigen::Index i = 0; i < response.size(); ++i) {
    response(i) *= std::polar(1.0, 2.0 * std::numbers::pi * frequencies_hz(i) * T * preview_steps_);
  }
  return response;
}

Signal PreviewFilter::apply(const Signal& u) const {
  Eigen::MatrixXd out(u.length(), u.channels());
  for (Eigen::Index c = 0; c < u.channels(); ++c) {
    const Signal one(u.samples().col(c), u.sample_time_s());
    out.col(c) = filter_causal(realization_, one).samples().col(0);
  }
  return shift_forward(Signal(std::move(out), u.sample_time_s()), preview_steps_);
}

}  // namespace fftune
