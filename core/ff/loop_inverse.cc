#include "core/ff/loop_inverse.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/inversion/stable_inversion.h"
#include "core/lti/interconnect.h"

namespace fftune {

LoopInverse apply_loop_inverse(const StateSpace& feedback, const StateSpace& feedforward, const Signal& x) {
  FFTUNE_CHECK_ARG(feedback.is_siso(), "feedback", "the loop inverse is SISO (seed 001, seed 003)");
  FFTUNE_CHECK_ARG(feedforward.is_siso(), "feedforward", "the loop inverse is SISO (seed 001, seed 003)");
  const StateSpace C = parallel(feedback, feedforward);
  StableInverse inverse = [&] {
    try {
      return stable_inverse(C);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("feedforward", "C_fb + C_ff has no inverse: " + e.reason());
    }
  }();
  const Eigen::Index r = inverse.preview_steps.size() > 0 ? inverse.preview_steps.maxCoeff() : 0;
  return LoopInverse{apply_stable_inverse(inverse, x, SignalExtension::kHoldLast), std::max<Eigen::Index>(0, x.length() - r)};
}

}  // namespace fftune
