// Root sets against the unit circle and z = 1.
#include "core/lti/stability.h"

#include <gtest/gtest.h>

#include <limits>

namespace fftune {
namespace {

TEST(RootsAtZOne, CountsTheRootsWithin1e6OfOne) {
  Eigen::VectorXcd r(6);
  r << 1.0, std::complex<double>(1.0 - 5e-7, 5e-7), 1.0 + 2e-6, -1.0, 0.0, std::complex<double>(0.0, 1.0);
  EXPECT_EQ(roots_at_z_one(r), 2);  // |r − 1| = 0 and 7.1e-7; 2e-6 is out
  EXPECT_EQ(roots_at_z_one(Eigen::VectorXcd(0)), 0);
  Eigen::VectorXcd nan(1);
  nan << std::complex<double>(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_EQ(roots_at_z_one(nan), 0);
}

}  // namespace
}  // namespace fftune
