#include "core/trajectory/reference.h"

#include "core/common/error.h"

namespace fftune {

const Signal& Reference::derivative(int order) const {
  switch (order) {
    case 0: return position;
    case 1: return velocity;
    case 2: return acceleration;
    case 3: return jerk;
    case 4: return snap;
    default: throw InvalidArgument("order", "derivative order must be 0..4, got " + std::to_string(order));
  }
}

Signal forward_difference(const Signal& x) {
  const Eigen::Index N = x.length();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(N, x.channels());
  if (N >= 2) d.topRows(N - 1) = (x.samples().bottomRows(N - 1) - x.samples().topRows(N - 1)) / x.sample_time_s();
  return Signal(std::move(d), x.sample_time_s());
}

Reference reference_from_samples(const Eigen::Ref<const Eigen::MatrixXd>& position, double sample_time_s) {
  FFTUNE_CHECK_ARG(position.rows() >= 2, "position", "needs at least 2 samples, got " + std::to_string(position.rows()));
  Signal p(position, sample_time_s);
  Signal v = forward_difference(p);
  Signal a = forward_difference(v);
  Signal j = forward_difference(a);
  Signal s = forward_difference(j);
  return Reference{std::move(p), std::move(v), std::move(a), std::move(j), std::move(s)};
}

}  // namespace fftune
