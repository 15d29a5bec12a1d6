#include "core/lti/conversions.h"

#include <gtest/gtest.h>

#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::same_roots;

Eigen::VectorXd grid() { return (Eigen::VectorXd(5) << 0.5, 3.0, 40.0, 200.0, 490.0).finished(); }

TEST(Conversions, TransferFunctionToStateSpaceKeepsResponse) {
  const auto G = TransferFunction::discrete(Eigen::Vector3d(0.2, -0.1, 0.05), Eigen::Vector4d(1, -2.2, 1.61, -0.39), 1e-3);
  const StateSpace ss = to_state_space(G);
  EXPECT_EQ(ss.states(), 3);
  EXPECT_LT((ss.frequency_response_siso(grid()) - G.frequency_response(grid())).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Conversions, ZpkCascadeKeepsResponseAndRoots) {
  Eigen::VectorXcd z(3), p(5);
  z << std::complex<double>(0.9, 0.3), std::complex<double>(0.9, -0.3), -0.5;
  p << 1.0, 1.0, std::complex<double>(0.95, 0.2), std::complex<double>(0.95, -0.2), 0.3;
  const Zpk G(z, p, 3.5, TimeBase::discrete(1e-3));
  const StateSpace ss = to_state_space(G);
  EXPECT_LT((ss.frequency_response_siso(grid()) - G.frequency_response(grid())).cwiseAbs().maxCoeff(),
            1e-11 * G.frequency_response(grid()).cwiseAbs().maxCoeff());
  const Zpk back = to_zpk(ss);
  EXPECT_TRUE(same_roots(back.zeros(), z, 1e-8));
  EXPECT_TRUE(same_roots(back.poles(), p, 1e-7));  // double pole at 1: ~sqrt(eps) accuracy
  EXPECT_NEAR(back.gain(), 3.5, 1e-10);
}

TEST(Conversions, StateSpaceToTransferFunctionRoundTrip) {
  const auto G = TransferFunction::discrete(Eigen::Vector2d(1.0, -0.9), Eigen::Vector3d(1, -1.1, 0.3), 1e-2);
  const TransferFunction back = to_transfer_function(to_state_space(G));
  // Same frequency response and same normalized coefficients.
  EXPECT_LT((back.frequency_response(grid() / 10) - G.frequency_response(grid() / 10)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(back.den()(1), -1.1, 1e-12);
  EXPECT_NEAR(back.den()(2), 0.3, 1e-12);
}

TEST(Conversions, ZpkTransferFunctionRoundTrip) {
  const auto G = TransferFunction::discrete(Eigen::Vector3d(2.0, -1.0, 0.08), Eigen::Vector3d(1, -0.5, 0.06), 1e-3);
  const Zpk z = to_zpk(G);
  EXPECT_NEAR(z.gain(), 2.0, 1e-15);
  const TransferFunction back = to_transfer_function(z);
  EXPECT_LT((back.num() - G.num()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((back.den() - G.den()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Conversions, ImproperTransferFunctionHasNoStateSpace) {
  const auto G = TransferFunction::discrete(Eigen::Vector3d(1, 0, 0), Eigen::Vector2d(1, -0.5), 1e-3);
  EXPECT_TRUE(testing::throws_invalid([&] { to_state_space(G); }, "num", "improper"));
}

TEST(Conversions, BalanceKeepsResponse) {
  // A badly scaled continuous companion form (coefficients spanning 1e15).
  const auto G = TransferFunction::continuous(Eigen::VectorXd::Constant(1, 1e15),
                                              (Eigen::VectorXd(4) << 1.0, 2e4, 3e8, 1e12).finished());
  const StateSpace ss = to_state_space(G);
  Eigen::VectorXd f = (Eigen::VectorXd(3) << 1.0, 1e3, 1e5).finished();
  const Eigen::VectorXcd a = ss.frequency_response_siso(f), b = G.frequency_response(f);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(a(i) - b(i)), 1e-12 * std::abs(b(i)));
}

}  // namespace
}  // namespace fftune
