#include "core/signal/filter.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <limits>
#include <vector>

#include "core/lti/conversions.h"
#include "core/stage/virtual_stage.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::throws_invalid;
const double kT = 1e-3;

Signal noise(Eigen::Index n, Eigen::Index c, std::uint64_t seed) { return Signal(seeded_normal(n, c, seed), kT); }

StateSpace mimo_system() {
  Eigen::Matrix3d A;
  A << 0.6, 0.2, 0.0, -0.1, 0.7, 0.1, 0.0, 0.3, 0.5;
  Eigen::MatrixXd B(3, 2);
  B << 1, 0, 0.5, 1, 0, 0.2;
  Eigen::MatrixXd C(2, 3);
  C << 1, 0, 0.3, 0, 1, 1;
  Eigen::Matrix2d D;
  D << 0.1, 0, 0.2, 0.3;
  return StateSpace::discrete(A, B, C, D, kT);
}

TEST(FilterCausal, StateSpaceEqualsConvolutionWithMarkovParameters) {
  const StateSpace G = mimo_system();
  const Signal u = noise(50, 2, 3);
  const Signal y = filter_causal(G, u);
  // y[k] = Σ_{i=0}^{k} M_i u[k − i] with M_0 = D, M_i = C A^{i−1} B.
  for (Eigen::Index k : {0, 1, 7, 49}) {
    Eigen::Vector2d expected = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i <= k; ++i) expected += G.markov_parameter(static_cast<int>(i)) * u.samples().row(k - i).transpose();
    EXPECT_LT((y.samples().row(k).transpose() - expected).norm(), 1e-12);
  }
}

TEST(FilterCausal, TransferFunctionEqualsItsStateSpace) {
  const auto G = TransferFunction::discrete(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(1, -1.3, 0.45), kT);
  const Signal u = noise(200, 2, 5);
  const Signal a = filter_causal(G, u);
  Eigen::MatrixXd b(200, 2);
  for (int c = 0; c < 2; ++c) b.col(c) = filter_causal(to_state_space(G), Signal(u.samples().col(c), kT)).samples().col(0);
  EXPECT_LT((a.samples() - b).cwiseAbs().maxCoeff(), 1e-12);
}

// A 10th-order SISO system (a random stable A of spectral radius 0.95, no structure the loops
// could lean on) against the convolution with its Markov parameters at samples across 2 000.
TEST(FilterCausal, TenthOrderSisoEqualsConvolutionWithMarkovParameters) {
  const Eigen::MatrixXd R = seeded_normal(10, 10, 21);
  const Eigen::MatrixXd A = 0.95 * R / R.eigenvalues().cwiseAbs().maxCoeff();
  const StateSpace G = StateSpace::discrete(A, seeded_normal(10, 1, 22), seeded_normal(1, 10, 23), Eigen::MatrixXd::Constant(1, 1, 0.4), kT);
  const Signal u = noise(2000, 1, 24);
  const Signal y = filter_causal(G, u);
  const Signal back = filter_anticausal(G, u);
  std::vector<double> markov{0.4};  // M_0 = D, M_i = C A^{i−1} B
  Eigen::VectorXd AkB = G.B();
  for (int i = 1; i < 2000; ++i, AkB = A * AkB) markov.push_back((G.C() * AkB)(0, 0));
  for (Eigen::Index k : {0, 1, 9, 10, 11, 500, 1999}) {
    double expected = 0.0, expected_back = 0.0;
    for (Eigen::Index i = 0; i <= k; ++i) expected += markov[static_cast<std::size_t>(i)] * u.samples()(k - i, 0);
    // Anticausal: y[k] = Σ_{i=0}^{N−1−k} M_i u[k + i].
    const Eigen::Index kb = 1999 - k;
    for (Eigen::Index i = 0; kb + i < 2000; ++i) expected_back += markov[static_cast<std::size_t>(i)] * u.samples()(kb + i, 0);
    EXPECT_NEAR(y.samples()(k, 0), expected, 1e-11) << k;
    EXPECT_NEAR(back.samples()(kb, 0), expected_back, 1e-11) << kb;
  }
}

TEST(FilterCausal, StaticGainHasNoStates) {
  Eigen::Matrix2d D;
  D << 2, -1, 0.5, 3;
  const StateSpace G = StateSpace::discrete(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 2), Eigen::MatrixXd(2, 0), D, kT);
  const Signal u = noise(30, 2, 4);
  EXPECT_LT((filter_causal(G, u).samples() - u.samples() * D.transpose()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(FilterAnticausal, EqualsReversedCausalFilteringOfReversedSignal) {
  const StateSpace G = mimo_system();
  const Signal u = noise(120, 2, 9);
  const Signal a = filter_anticausal(G, u);
  const Signal reversed(u.samples().colwise().reverse(), kT);
  const Eigen::MatrixXd b = filter_causal(G, reversed).samples().colwise().reverse();
  EXPECT_LT((a.samples() - b).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(FilterZeroPhase, SymmetricFirHasNoDelayAndRenormalizesEnds) {
  const Eigen::Vector3d taps(0.25, 0.5, 0.25);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(9, 1);
  x(4, 0) = 1.0;  // impulse in the middle: the output is the taps, centred
  const Signal y = filter_zero_phase_fir(taps, Signal(x, kT), FirEdge::kZero);
  EXPECT_DOUBLE_EQ(y.samples()(3, 0), 0.25);
  EXPECT_DOUBLE_EQ(y.samples()(4, 0), 0.5);
  EXPECT_DOUBLE_EQ(y.samples()(5, 0), 0.25);
  const Signal c(Eigen::MatrixXd::Constant(9, 1, 2.0), kT);
  EXPECT_DOUBLE_EQ(filter_zero_phase_fir(taps, c, FirEdge::kZero).samples()(0, 0), 1.5);        // half the taps
  EXPECT_DOUBLE_EQ(filter_zero_phase_fir(taps, c, FirEdge::kRenormalize).samples()(0, 0), 2.0);  // constant kept
}

TEST(FilterZeroPhase, RejectsAsymmetricOrEvenTaps) {
  const Signal u = noise(10, 1, 1);
  EXPECT_TRUE(throws_invalid([&] { filter_zero_phase_fir(Eigen::Vector3d(0.2, 0.5, 0.3), u, FirEdge::kZero); }, "taps", "symmetric"));
  EXPECT_TRUE(throws_invalid([&] { filter_zero_phase_fir(Eigen::Vector2d(0.5, 0.5), u, FirEdge::kZero); }, "taps", "odd"));
}

TEST(ShiftForward, AdvancesAndDelaysWithZeroFill) {
  Eigen::MatrixXd x(4, 1);
  x << 1, 2, 3, 4;
  EXPECT_EQ(shift_forward(Signal(x, kT), 1).samples(), (Eigen::MatrixXd(4, 1) << 2, 3, 4, 0).finished());
  EXPECT_EQ(shift_forward(Signal(x, kT), -2).samples(), (Eigen::MatrixXd(4, 1) << 0, 0, 1, 2).finished());
  EXPECT_EQ(shift_forward(Signal(x, kT), 9).samples(), Eigen::MatrixXd::Zero(4, 1));
}

TEST(Filter, RejectsMismatchedSignals) {
  const StateSpace G = mimo_system();
  EXPECT_TRUE(throws_invalid([&] { filter_causal(G, noise(10, 3, 1)); }, "signal", "channels"));
  EXPECT_TRUE(throws_invalid([&] { filter_causal(G, Signal(Eigen::MatrixXd::Zero(10, 2), 2e-3)); }, "signal", "sample time"));
  EXPECT_TRUE(throws_invalid([] { Signal(Eigen::MatrixXd::Constant(3, 1, std::numeric_limits<double>::quiet_NaN()), kT); }, "samples", "not finite"));
}

}  // namespace
}  // namespace fftune
