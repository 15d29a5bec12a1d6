#include "core/lti/stability.h"

#include <algorithm>
#include <limits>

namespace fftune {

double stability_measure(const Eigen::Ref<const Eigen::VectorXcd>& roots, const TimeBase& time_base) {
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < roots.size(); ++i) {
    worst = std::max(worst, time_base.is_discrete() ? std::abs(roots(i)) : roots(i).real());
  }
  return worst;
}

bool roots_are_stable(const Eigen::Ref<const Eigen::VectorXcd>& roots, const TimeBase& time_base) {
  const double measure = stability_measure(roots, time_base);
  return time_base.is_discrete() ? measure < 1.0 : measure < 0.0;
}

int roots_at_z_one(const Eigen::Ref<const Eigen::VectorXcd>& roots) {
  int count = 0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) count += std::abs(roots(i) - 1.0) < 1e-6 ? 1 : 0;
  return count;
}

}  // namespace fftune
