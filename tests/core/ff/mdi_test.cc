// Model-data integrated ILC (seed 003 Procedure 1, Theorem 2).
#include "core/ff/mdi.h"

#include <gtest/gtest.h>

#include <map>

#include "core/ff/procedures.h"
#include "core/inversion/approximate_inverse.h"
#include "core/lti/conversions.h"
#include "core/lti/polynomial.h"
#include "core/signal/filter.h"
#include "core/lti/zpk.h"
#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/trajectory/triangle.h"
#include "tests/core/ff/ff_fixtures.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

using testing::same_roots;
using testing::throws_invalid;

// Seed 003 eq. 33: C_mb holds the poles and the stable zeros of eq. 32; the NMP pair
// z² − 2.03z + 5.045 stays out. 8 poles, 5 stable zeros: the literal structure has d = 3 (eq. 33
// prints z³), the shifted one d = 2; G₀ = z^{-1} C_mb either way.
TEST(MdiTest, ModelPartOfThePiezoPlantKeepsPolesAndStableZeros) {
  const AxisModel axis = make_preset("feng-piezo");
  const Zpk plant = siso_zpk(axis.plant);
  ASSERT_EQ(plant.poles().size(), 8);
  for (MdiStructure structure : {MdiStructure::kLiteral, MdiStructure::kShifted}) {
    const MdiModelPart part = mdi_model_part(axis.plant, 1.0, structure);
    EXPECT_TRUE(same_roots(part.g0.zeros(), plant.poles(), 1e-9));
    ASSERT_EQ(part.excluded_zeros.size(), 2);
    for (Eigen::Index i = 0; i < 2; ++i) EXPECT_NEAR(std::abs(part.excluded_zeros(i)), std::sqrt(5.045), 1e-9);
    const int d = structure == MdiStructure::kLiteral ? 3 : 2;
    EXPECT_EQ(part.paper_d, d) << to_string(structure);
    // G₀ = A/(z^{d+1} B_s): the 5 stable zeros and d + 1 poles at the origin, all inside.
    EXPECT_EQ(part.g0.poles().size(), 5 + d + 1);
    for (Eigen::Index i = 0; i < part.g0.poles().size(); ++i) EXPECT_LT(std::abs(part.g0.poles()(i)), 1.0);
  }
  EXPECT_EQ(mdi_model_part(axis.plant).paper_d, 2);  // the default: shifted
}

// The controller is eq. 17 + 19 written out: u_ff = Σ_j θ_j z^{-j} C_mb r with C_mb = A/(z^d B_s)
// built here from the plant's own poles and stable zeros as transfer functions (d = 3 literal,
// 2 shifted), filtered tap by tap — independent of MdiController's G₀ and FIR. The expanded
// 8th-order polynomials with poles at |z| ≈ 0.9998 lose about 8 digits: 1e-6 relative (a
// one-sample shift changes u_ff by ~1e-2).
TEST(MdiTest, BothStructuresAreEquation17AfterEquation16) {
  const AxisModel axis = make_preset("feng-piezo");
  const Reference r = triangle_reference({0.1, 2e-6, 1, 0.01, 0.03}, axis.sample_time_s);
  const ZeroFactorization f = factorize_zeros(siso_zpk(axis.plant), 1.0);
  const Eigen::Vector4d theta(3e6, 4e6, -1e6, -2e6);
  for (MdiStructure structure : {MdiStructure::kLiteral, MdiStructure::kShifted}) {
    const int d = structure == MdiStructure::kLiteral ? 3 : 2;
    // C_mb = A(z) / (z^d B_s(z)) in descending powers; improper by one when d = 2: apply
    // A/(z^{d+1} B_s) and advance the result by one sample.
    Eigen::VectorXd den = poly_from_roots(f.stable_zeros);
    den.conservativeResize(den.size() + d + 1);
    den.tail(d + 1).setZero();
    const TransferFunction delayed_cmb = TransferFunction::discrete(poly_from_roots(f.poles), den, axis.sample_time_s);
    const Eigen::VectorXd c = filter_causal(to_state_space(delayed_cmb), r.position).channel(0);  // z^{-1} C_mb r
    const Eigen::Index N = c.size();
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(N);
    for (int j = 1; j <= 4; ++j)  // θ_j z^{-j} C_mb r = θ_j z^{-(j−1)} (z^{-1} C_mb r)
      expected.tail(N - (j - 1)) += theta(j - 1) * c.head(N - (j - 1));
    const MdiController mdi{mdi_model_part(axis.plant, 1.0, structure), theta};
    const Eigen::VectorXd got = mdi.feedforward(r.position).channel(0);
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff()) << to_string(structure);
  }
  // The two differ by one sample: shifted(k) = literal(k + 1).
  const Eigen::VectorXd lit = MdiController{mdi_model_part(axis.plant, 1.0, MdiStructure::kLiteral), theta}.feedforward(r.position).channel(0);
  const Eigen::VectorXd sh = MdiController{mdi_model_part(axis.plant, 1.0, MdiStructure::kShifted), theta}.feedforward(r.position).channel(0);
  EXPECT_LT((sh.head(sh.size() - 1) - lit.tail(lit.size() - 1)).cwiseAbs().maxCoeff(), 1e-9 * sh.cwiseAbs().maxCoeff());
  EXPECT_EQ(mdi_structure_from_string("literal"), MdiStructure::kLiteral);
  EXPECT_TRUE(throws_invalid([] { mdi_structure_from_string("z3"); }, "structure"));
}

// G₀ is computed in state space (cancellable_inverse, no factored form): it equals the paper's
// A/(z^{deg A − deg B_s} B_s) assembled from the factored form of eq. 32 where that exists.
TEST(MdiTest, ModelPartInStateSpaceEqualsTheFactoredConstruction) {
  const AxisModel axis = make_preset("feng-piezo");
  const MdiModelPart part = mdi_model_part(axis.plant);
  ASSERT_TRUE(part.realization);
  const ZeroFactorization f = factorize_zeros(siso_zpk(axis.plant));
  const Eigen::Index delay = f.poles.size() - f.stable_zeros.size();
  const Zpk g0(f.poles, concatenate_roots({f.stable_zeros, Eigen::VectorXcd::Zero(delay)}), 1.0, TimeBase::discrete(axis.sample_time_s));
  const Eigen::VectorXd freq = Eigen::VectorXd::LinSpaced(50, 1.0, 4900.0);
  const Eigen::VectorXcd a = part.g0_system().frequency_response_siso(freq), b = g0.frequency_response(freq);
  EXPECT_LT(((a - b).array() / b.array()).abs().maxCoeff(), 1e-9);
  EXPECT_EQ(part.paper_d, static_cast<int>(delay) - 1);
  EXPECT_TRUE(same_roots(part.excluded_zeros, f.unstable_zeros, 1e-9));
  EXPECT_NEAR(part.plant_gain, f.gain, 1e-12 * std::abs(f.gain));
}

// A biproper, minimum-phase loop small enough for the lifted oracle.
struct SmallLoop {
  double T;
  StateSpace plant, feedback;
  Reference reference;
};

SmallLoop small_loop() {
  const double T = 1e-3;
  // Plant with a NMP zero at z = −1.6 (left out of C_mb) and a lightly damped pair.
  const TimeBase tb = TimeBase::discrete(T);
  Eigen::VectorXcd zeros(2), poles(3);
  zeros << -1.6, 0.5;
  poles << std::polar(0.97, 0.2), std::polar(0.97, -0.2), 0.9;
  const StateSpace plant = to_state_space(Zpk(zeros, poles, 0.02, tb));
  // PI-like biproper feedback: C_fb = 0.05 (z − 0.9)/(z − 1) (closed loop stable).
  Eigen::VectorXcd kz(1), kp(1);
  kz << 0.9;
  kp << 1.0;
  // A triangle (as in seed 003): its corners excite the taps; on a smooth fourth-order move the
  // delayed copies z^{-j} G₀ r of a 1 kHz loop are collinear to 1e-17 and the update refuses.
  return SmallLoop{T, plant, to_state_space(Zpk(kz, kp, 0.05, tb)), triangle_reference({0.2, 1e-3, 2, 0.05, 0.2}, T)};
}

// Theorem 2 computed by filtering equals the lifted N × N form, for each weighting and for a
// non-zero θ_i (so C = C_fb + C_ff differs from C_fb).
TEST(MdiTest, FilteredUpdateEqualsLiftedOracle) {
  const SmallLoop l = small_loop();
  VirtualStage stage(VirtualStageConfig{l.plant, l.feedback, FeedforwardStructure::kParallel,
                                        Eigen::VectorXd::Constant(1, 1e-6), 3, std::nullopt});
  // The oracle inverts C = C_fb + C_ff as a lower-triangular Toeplitz matrix, so C must be
  // minimum phase. Shifted: θ near its first update from θ = 0 (max |zero of C| 0.984). Literal:
  // C_ff is strictly proper and C_fb's feedthrough small (0.05), so C_fb + C_ff has a zero
  // outside the circle for any θ that matters (1.25 at θ/1000, 107 at its first update) — the
  // stable inversion of the fast path handles that, the oracle cannot: the literal update is
  // compared from θ_i = 0 (C = C_fb), where its R and U already carry the literal G₀.
  for (MdiStructure structure : {MdiStructure::kShifted, MdiStructure::kLiteral}) {
    MdiController c{mdi_model_part(l.plant, 1.0, structure), Eigen::VectorXd::Zero(4)};
    if (structure == MdiStructure::kShifted) c.theta << 24.0, 10.0, -7.0, -8.0;
    const TrialSignals t = stage.run({l.reference.position, c.feedforward(l.reference.position), std::nullopt});
    for (const MdiSettings& s : {MdiSettings{4, 1.0, 0.0, 0.0}, MdiSettings{4, 1.0, 1e-3, 0.0}, MdiSettings{4, 1.0, 0.0, 1e-2},
                                 MdiSettings{4, 2.0, 1e-4, 1e-3}}) {
      const MdiUpdate fast = mdi_update(l.feedback, c, t.r, t.y, t.e, s);
      const MdiUpdate slow = mdi_update_lifted(l.feedback, c, t.r, t.y, t.e, s);
      EXPECT_LT((fast.theta_next - slow.theta_next).norm(), 1e-9 * slow.theta_next.norm())
          << to_string(structure) << ": we " << s.we << " wu " << s.wu << " wdu " << s.wdu;
    }
    MdiSettings ls;
    ls.estimator = BasisEstimator::kLeastSquares;
    ls.wdu = 1e-3;
    const MdiUpdate fast = mdi_update(l.feedback, c, t.r, t.y, t.e, ls);
    const MdiUpdate slow = mdi_update_lifted(l.feedback, c, t.r, t.y, t.e, ls);
    EXPECT_LT((fast.theta_next - slow.theta_next).norm(), 1e-9 * slow.theta_next.norm()) << to_string(structure);
  }
}

// The default structure, by measurement on feng-piezo (fixed r2, 8 tasks from θ = 0, seed 003
// Table 1's setting): with the paper's IV estimator the literal structure diverges — 7.5 nm at
// task 2, then 345, 749, 24, 2150, 134 nm rms with the amplifier clipping at ±5 V in tasks 3, 4,
// 6, 7 (without the limit: 88 → 450 nm and 10.7 µm max), its IV equations 10–70× worse
// conditioned (9·10⁴ → 1.7·10⁶) than the shifted one's (2·10⁴), which holds 10.1 nm rms (255 nm
// max) and never asks more than 1.2 V. With least squares both converge: literal 3.2 nm / 32 nm
// max, shifted 2.8 / 23 nm.
TEST(MdiTest, ShiftedStructureIsTheDefaultBecauseTheLiteralOneDivergesUnderIv) {
  const AxisModel axis = feng_piezo();
  const Reference r2 = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  std::map<std::string, CompareResult> runs;
  for (MdiStructure structure : {MdiStructure::kLiteral, MdiStructure::kShifted}) {
    VirtualStage stage(axis.simulator);
    CompareSpec spec;
    spec.methods = {"mdi", "mdi_ls"};
    spec.mdi_structure = structure;
    runs.emplace(to_string(structure), compare_methods(axis, stage, {{&r2, 8}}, spec, nullptr));
  }
  const auto rms = [&](const std::string& s, const std::string& m, int it) { return runs.at(s).iterations[static_cast<std::size_t>(it)].rms.at(m); };
  const auto max_abs = [&](const std::string& s, const std::string& m) { return runs.at(s).iterations.back().max_abs.at(m); };
  // Literal + IV: good at task 2, then past the feedback-only error, driving the amplifier into
  // its limit.
  EXPECT_LT(rms("literal", "mdi", 2), 10e-9);
  double worst = 0.0;
  int clipped = 0;
  for (int it = 3; it < 8; ++it) {
    worst = std::max(worst, rms("literal", "mdi", it));
    clipped += runs.at("literal").iterations[static_cast<std::size_t>(it)].saturated_samples.at("mdi");
  }
  EXPECT_GT(worst, 5.0 * rms("literal", "mdi", 0));
  EXPECT_GT(clipped, 0);
  for (const auto& row : runs.at("shifted").iterations) {
    EXPECT_EQ(row.saturated_samples.at("mdi"), 0) << "iteration " << row.iteration;
    EXPECT_LT(row.max_u.at("mdi"), 2.0) << "iteration " << row.iteration;  // V, of ±5
  }
  // Shifted + IV: converged at the level of Table 1's MDI row (paper 16.0 nm rms, 62 nm max).
  EXPECT_NEAR(rms("shifted", "mdi", 7), 10.1e-9, 2e-9);
  EXPECT_LT(std::abs(rms("shifted", "mdi", 7) - rms("shifted", "mdi", 4)), 1e-9);
  // Least squares: both converge, the shifted one lower.
  EXPECT_LT(rms("literal", "mdi_ls", 7), 4e-9);
  EXPECT_LT(rms("shifted", "mdi_ls", 7), rms("literal", "mdi_ls", 7));
  EXPECT_LT(max_abs("shifted", "mdi_ls"), max_abs("literal", "mdi_ls"));
}

// The predicted error ê(θ) = e_i − R(θ − θ_i) of eq. 23 is what the next task measures on a
// noise-free LTI loop; the IV update makes the next error orthogonal to the instruments
// (Zᵀ e_{i+1} = 0, eq. 25–26 with w_u = w_du = 0) and the least-squares one minimizes it.
TEST(MdiTest, UpdateMeetsItsCriterionOnTheNextTask) {
  const AxisModel axis = make_preset("feng-piezo");
  VirtualStageConfig cfg = axis.simulator;
  cfg.noise_std = Eigen::VectorXd::Zero(1);
  VirtualStage stage(cfg);
  const Reference r = triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, axis.sample_time_s);
  const Eigen::Index N = r.length();
  MdiController c{mdi_model_part(axis.plant), Eigen::VectorXd::Zero(4)};
  const TrialSignals t0 = stage.run({r.position, c.feedforward(r.position), std::nullopt});

  MdiSettings iv;
  MdiController next = c;
  next.theta = mdi_update(axis.feedback, c, t0.r, t0.y, t0.e, iv).theta_next;
  const TrialSignals t1 = stage.run({r.position, next.feedforward(r.position), std::nullopt});
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(N, 4);
  for (int j = 1; j <= 4; ++j) Z.col(j - 1).tail(N - j) = r.position.channel(0).head(N - j);
  const Eigen::VectorXd corr = Z.transpose() * t1.e.channel(0);
  const Eigen::VectorXd scale = Z.colwise().norm().transpose() * t1.e.channel(0).norm();
  EXPECT_LT(corr.cwiseQuotient(scale).cwiseAbs().maxCoeff(), 1e-6);

  MdiSettings ls;
  ls.estimator = BasisEstimator::kLeastSquares;
  MdiController best = c;
  best.theta = mdi_update(axis.feedback, c, t0.r, t0.y, t0.e, ls).theta_next;
  const double rms_best = error_metrics(stage.run({r.position, best.feedforward(r.position), std::nullopt}).e).rms(0);
  // Perturbing any tap by 1 % of the largest worsens the measured error (a minimum of ‖ê‖).
  for (int j = 0; j < 4; ++j)
    for (double sign : {-1.0, 1.0}) {
      MdiController p = best;
      p.theta(j) += sign * 0.01 * best.theta.cwiseAbs().maxCoeff();
      EXPECT_GT(error_metrics(stage.run({r.position, p.feedforward(r.position), std::nullopt}).e).rms(0), rms_best);
    }
  // Measured on this virtual piezo (1 nm noise off): feedback alone 237 nm rms, MDI-LS 3.9 nm.
  EXPECT_LT(rms_best, 0.05 * error_metrics(t0.e).rms(0));
}

TEST(MdiTest, ControllerIsTheFirAfterTheModelPart) {
  const SmallLoop l = small_loop();
  MdiController c{mdi_model_part(l.plant), Eigen::VectorXd::Zero(3)};
  c.theta << 2.0, -0.5, 0.25;
  Eigen::VectorXd f(3);
  f << 1.0, 50.0, 400.0;
  const Eigen::VectorXcd h = c.frequency_response(f);
  const Eigen::VectorXcd g0 = c.model.g0.frequency_response(f);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const std::complex<double> zinv = std::polar(1.0, -2 * std::numbers::pi * f(i) * l.T);
    const std::complex<double> fir = c.theta(0) + c.theta(1) * zinv + c.theta(2) * zinv * zinv;
    EXPECT_LT(std::abs(h(i) - fir * g0(i)), 1e-9 * std::abs(h(i)));
    EXPECT_LT(std::abs(c.system().evaluate(1.0 / zinv)(0, 0) - h(i)), 1e-8 * std::abs(h(i)));
  }
  const Signal u = c.feedforward(l.reference.position);
  ASSERT_TRUE(loop_systems(l.plant, l.feedback).sensitivity.is_stable());
  EXPECT_TRUE(throws_invalid([&] { c.feedforward(Signal(l.reference.position.samples(), 2 * l.T)); }, "reference"));
  EXPECT_EQ(u.length(), l.reference.length());
}

TEST(MdiTest, BadInputNamesTheField) {
  const SmallLoop l = small_loop();
  MdiController c{mdi_model_part(l.plant), Eigen::VectorXd::Zero(4)};
  const Signal r = l.reference.position;
  // A pair, not a structured binding: lambdas capture bindings only from C++20 on, which Clang 14 lacks.
  for (const auto& bad : {std::pair{MdiSettings{0, 1, 0, 0}, "taps"}, std::pair{MdiSettings{4, 0, 0, 0}, "we"},
                          std::pair{MdiSettings{4, 1, -1, 0}, "wu"}, std::pair{MdiSettings{4, 1, 0, -1}, "wdu"}})
    EXPECT_TRUE(throws_invalid([&] { mdi_update(l.feedback, c, r, r, r, bad.first); }, bad.second));
  EXPECT_TRUE(throws_invalid([&] { mdi_update(l.feedback, c, r, r, r, MdiSettings{3, 1, 0, 0}); }, "theta"));
  const Signal shorter(r.samples().topRows(r.length() - 1), l.T);
  EXPECT_TRUE(throws_invalid([&] { mdi_update(l.feedback, c, r, shorter, r, MdiSettings{}); }, "y"));
  const Signal rest = Signal::zeros(r.length(), 1, l.T);
  EXPECT_TRUE(throws_invalid([&] { mdi_update(l.feedback, c, rest, rest, rest, MdiSettings{}); }, "reference"));
  EXPECT_TRUE(throws_invalid([&] { mdi_model_part(to_state_space(Zpk(Eigen::VectorXcd(0), Eigen::VectorXcd(0), 1.0, TimeBase::discrete(l.T)))); }, "plant"));
}

}  // namespace
}  // namespace fftune
