#include "core/lti/conversions.h"

#include <gtest/gtest.h>

#include <iostream>
#include <numbers>

#include "core/lti/delay.h"
#include "core/lti/interconnect.h"
#include "core/lti/minimal_realization.h"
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
  // The largest |G| is at 0.5 Hz, next to the double pole at z = 1: there (zI − A) has a condition
  // number of about |z − 1|⁻² ≈ 10⁵, so 10⁻¹¹ relative is the rounding level of any backward-stable
  // solve (the Hessenberg evaluation gives 2.2·10⁻¹¹, the dense LU had given less).
  EXPECT_LT((ss.frequency_response_siso(grid()) - G.frequency_response(grid())).cwiseAbs().maxCoeff(),
            1e-10 * G.frequency_response(grid()).cwiseAbs().maxCoeff());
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

// tf (0.1 z + 0.05)/(z² − (p + 0.5) z + 0.7) behind a shift register of k samples, reduced by
// minimal_realization (its orthogonal transformations fill in the structural zeros), as the JSON
// model reader builds a delayed model, for poles p up to 3·10⁴ (fuzz_model_json's finding 5 was
// p = 31 000, k = 7). to_zpk either returns a factored form whose frequency response is the
// state space's (an independent evaluation, (zI − A)⁻¹ per frequency) or throws
// NumericalFailure; a well-scaled model (|p| ≤ 2) is always factored, with its one zero −0.5.
// (Refused on 2026-12-15: 5 of the 20, those where p^k ≥ 10¹⁷ — p = 10, k = 24; p = 300 and
// 31 000 with k = 7 and 24: the growth of A^k B buries the Markov parameters in rounding.)
// A pole far outside the unit circle behind a delay (fuzz/regressions/model_json/tf_*): the
// delay is structural (series with a shift chain, as model_from_json builds it), so to_zpk peels
// it and factors the second-order rest — every case factored, with the zero at −0.5.
// Rotated by an orthogonal change of coordinates the delay is no longer visible as structure;
// then the form must reproduce the response or be refused (7 of the 20 are, all with an unstable
// pole: p ≥ 2 behind 7 or 24 samples).
TEST(Conversions, BadlyScaledDelayedModelIsFactoredCorrectlyOrRefused) {
  const double T = 2e-4;
  Eigen::VectorXd f(7);
  f << 1, 10, 100, 500, 1000, 2000, 2400;
  int refused = 0, cases = 0;
  for (double p : {0.3, 2.0, 10.0, 300.0, 31000.0}) {
    for (int k : {0, 1, 7, 24}) {
      SCOPED_TRACE("p = " + std::to_string(p) + ", k = " + std::to_string(k));
      const StateSpace plant = to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.1, 0.05), Eigen::Vector3d(1, -(p + 0.5), 0.7), T));
      const StateSpace G = minimal_realization(series(delay_chain(k, 1, TimeBase::discrete(T)), plant));
      const Zpk structural = to_zpk(G);
      EXPECT_TRUE(same_roots(structural.zeros(), Eigen::VectorXcd::Constant(1, -0.5), 1e-8));
      EXPECT_EQ((structural.poles().array() == 0.0).count(), k);
      // The truth: z^{-k} · plant's own polynomials.
      const auto truth = TransferFunction::discrete(Eigen::Vector2d(0.1, 0.05), Eigen::Vector3d(1, -(p + 0.5), 0.7), T).frequency_response(f);
      for (Eigen::Index i = 0; i < f.size(); ++i) {
        const std::complex<double> expected = truth(i) * std::polar(1.0, -2.0 * std::numbers::pi * f(i) * k * T);
        EXPECT_LT(std::abs(structural.frequency_response(f)(i) - expected), 1e-9 * std::abs(expected)) << f(i) << " Hz";
      }
      // Rotated: a Householder reflection of all states.
      const int n = G.states();
      const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0).normalized();
      const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n) - 2.0 * v * v.transpose();
      const StateSpace rotated(H * G.A() * H, H * G.B(), G.C() * H, G.D(), G.time_base());
      ++cases;
      try {
        const Zpk z = to_zpk(rotated);
        const Eigen::VectorXcd reference = rotated.frequency_response_siso(f);
        EXPECT_LT(((z.frequency_response(f) - reference).array() / reference.array()).abs().maxCoeff(), 1e-6);
        if (p <= 2.0) {
          EXPECT_TRUE(same_roots(z.zeros(), Eigen::VectorXcd::Constant(1, -0.5), 1e-8));
        }
      } catch (const NumericalFailure& e) {
        ++refused;
        std::cout << "rotated, refused: p = " << p << ", k = " << k << "\n";
        EXPECT_GT(p, 1.0) << e.what();  // only an unstable plant (A^k B growing) may be refused
      }
    }
  }
  RecordProperty("refused", refused);
  std::cout << refused << " of " << cases << " badly scaled delayed models refused once rotated\n";
}

// The display form reports instead of throwing: for a model to_zpk refuses (a pole at 300
// behind 24 samples, rotated so the delay is no longer structure) factored_form says why, in
// to_zpk's words, with the error it measured; for a well-scaled one it is verified to 1e-12.
TEST(FactoredForm, ReportsWhatToZpkWouldRefuse) {
  const double T = 2e-4;
  const StateSpace plant = to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.1, 0.05), Eigen::Vector3d(1, -300.5, 0.7), T));
  const StateSpace G = minimal_realization(series(delay_chain(24, 1, TimeBase::discrete(T)), plant));
  const int n = G.states();
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0).normalized();
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n) - 2.0 * v * v.transpose();
  const StateSpace rotated(H * G.A() * H, H * G.B(), G.C() * H, G.D(), G.time_base());
  std::string refusal;
  try {
    to_zpk(rotated);
  } catch (const NumericalFailure& e) {
    refusal = e.what();
  }
  ASSERT_FALSE(refusal.empty()) << "the premise: to_zpk refuses this model";
  const FactoredForm form = factored_form(rotated);
  EXPECT_FALSE(form.verified);
  EXPECT_EQ(form.problem, refusal);
  const FactoredForm good = factored_form(plant);
  EXPECT_TRUE(good.verified);
  EXPECT_LT(good.relative_error, 1e-12);
  EXPECT_TRUE(good.problem.empty());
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
