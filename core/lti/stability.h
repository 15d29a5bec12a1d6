#pragma once
/// @file
/// Stability of root sets with respect to a time base.

#include <Eigen/Core>

#include "core/lti/time_base.h"

namespace fftune {

/// True iff every root is strictly stable: |r| < 1 (discrete) or Re r < 0 (continuous).
bool roots_are_stable(const Eigen::Ref<const Eigen::VectorXcd>& roots, const TimeBase& time_base);

/// Largest |r| (discrete: spectral radius) or largest Re r (continuous: spectral abscissa);
/// −inf for an empty set.
double stability_measure(const Eigen::Ref<const Eigen::VectorXcd>& roots, const TimeBase& time_base);

/// Roots within 1e-6 of z = 1: a discrete system's integrators (poles) or differentiators (zeros).
int roots_at_z_one(const Eigen::Ref<const Eigen::VectorXcd>& roots);

}  // namespace fftune
