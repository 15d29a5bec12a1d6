// (C_fb + C_ff)^{-1} on whole trials (seed 001 eq. 15, seed 003 eq. 22–24).
#include "core/ff/loop_inverse.h"

#include <gtest/gtest.h>

#include "core/ff/basis.h"
#include "core/lti/interconnect.h"
#include "core/lti/transmission_zeros.h"
#include "core/presets/presets.h"
#include "core/signal/filter.h"
#include "core/trajectory/triangle.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

// The piezo's feedback (PI · notch · 2nd-order low-pass) is strictly proper of relative degree
// 2 and integrates: C_fb x for a triangle x does not return to zero. w = C_fb^{-1}(C_fb x)
// equals x on the first N − 2 samples (to rounding) and the result says so.
TEST(LoopInverseTest, StrictlyProperIntegratingFeedbackIsExactOnTheValidRows) {
  const AxisModel axis = make_preset("feng-piezo");
  const double T = axis.sample_time_s;
  const Signal x = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, T).position;
  const Signal y = filter_causal(axis.feedback, x);
  const StateSpace none = StateSpace::gain(Eigen::MatrixXd::Zero(1, 1), TimeBase::discrete(T));
  const LoopInverse w = apply_loop_inverse(axis.feedback, none, y);
  const Eigen::Index N = x.length();
  ASSERT_EQ(w.valid_samples, N - 2);
  EXPECT_LT((w.signal.channel(0).head(N - 2) - x.channel(0).head(N - 2)).norm(), 1e-9 * x.channel(0).norm());
}

// With a basis feedforward C_fb + C_ff becomes biproper, and its zeros — the poles of the
// inverse — can leave the unit circle; the stable inversion runs those modes backwards. For an x
// that is zero near both ends, w = C^{-1}(C x) is x on every sample.
TEST(LoopInverseTest, NonMinimumPhaseLoopIsInvertedByTheStableInversion) {
  const AxisModel axis = make_preset("feng-piezo");
  const double T = axis.sample_time_s;
  Eigen::VectorXd theta(2);
  theta << 1.0, 0.0;  // 1 V s/m of velocity feedforward: C_fb + C_ff has zeros outside the circle
  const StateSpace ff = basis_system({BasisTerm::kVelocity, BasisTerm::kAcceleration}, theta, T);
  const StateSpace C = parallel(axis.feedback, ff);
  Eigen::Index outside = 0;
  const Eigen::VectorXcd z = transmission_zeros(C);
  for (Eigen::Index i = 0; i < z.size(); ++i) outside += std::abs(z(i)) > 1.0;
  ASSERT_GT(outside, 0) << "the test needs a non-minimum-phase C";
  const Eigen::Index N = 3000;
  Eigen::VectorXd bump = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 1000; k < 2000; ++k) bump(k) = std::pow(std::sin(std::numbers::pi * (k - 1000) / 1000.0), 4);
  const Signal x(bump, T);
  const LoopInverse w = apply_loop_inverse(axis.feedback, ff, filter_causal(C, x));
  EXPECT_EQ(w.valid_samples, N);
  EXPECT_LT((w.signal.channel(0) - bump).norm(), 1e-8 * bump.norm());
}

TEST(LoopInverseTest, MismatchedSystemsAreRejected) {
  const AxisModel axis = make_preset("feng-piezo");
  const StateSpace other = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(2 * axis.sample_time_s));
  const Signal x = Signal::zeros(10, 1, axis.sample_time_s);
  EXPECT_THROW(apply_loop_inverse(axis.feedback, other, x), InvalidArgument);
  const AxisModel mimo = bristow_pkm();
  EXPECT_TRUE(testing::throws_invalid([&] { apply_loop_inverse(mimo.feedback, mimo.feedback, x); }, "feedback"));
}

}  // namespace
}  // namespace fftune
