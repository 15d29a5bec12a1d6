#include "core/presets/presets.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/lti/interconnect.h"
#include "core/lti/loop_analysis.h"
#include "core/lti/transmission_zeros.h"
#include "core/presets/dai_parameters.h"
#include "tests/core/test_util.h"

namespace fftune {
namespace {

// data/dai/README.md gives GcDis176Hz's zeros, poles and gain and the loop figures
// measured with GNU Octave's control package on the seed plant: our constants must be the file's
// and our loop analysis must reproduce Octave's figures.
TEST(DaiDoubleMass, ControllerConstantsAreTheAuthorsFile) {
  std::ifstream in(std::string(FFTUNE_DATA_DIR) + "/dai/gc_dis_176hz.json");
  ASSERT_TRUE(in) << "missing data/dai/gc_dis_176hz.json";
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["sample_time_s"].get<double>(), dai::kSampleTimeS);
  EXPECT_DOUBLE_EQ(j["gain_k"].get<double>(), dai::kGcGain);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(j["zeros"][i][0].get<double>(), dai::kGcZeros[i]);
    EXPECT_DOUBLE_EQ(j["poles"][i][0].get<double>(), dai::kGcPoles[i]);
  }
}

TEST(DaiDoubleMass, LoopReproducesTheMarginsMeasuredByTheAuthorsData) {
  const AxisModel axis = dai_double_mass();
  const LoopAnalysis a = analyze_loop(axis.plant, axis.feedback, 1.0);
  ASSERT_TRUE(a.closed_loop_stable);
  EXPECT_NEAR(a.closed_loop_spectral_radius, 0.9785, 5e-5);
  EXPECT_NEAR(a.peak_sensitivity_db, 12.15, 0.01);
  EXPECT_NEAR(a.peak_sensitivity_hz, 310.8, 0.5);
  const SisoMargins& m = a.channels[0];
  ASSERT_EQ(m.gain_crossovers.size(), 3u);  // 176 Hz, and |L| > 1 between 601 and 758 Hz
  EXPECT_NEAR(m.bandwidth_hz(), 176.08, 0.01);
  EXPECT_NEAR(m.phase_margin_deg(), 44.5, 0.05);
  EXPECT_NEAR(m.gain_crossovers[1].frequency_hz, 601.0, 1.0);
  EXPECT_NEAR(m.gain_crossovers[2].frequency_hz, 758.0, 1.0);
  ASSERT_EQ(m.phase_crossovers.size(), 3u);
  EXPECT_NEAR(m.phase_crossovers[0].frequency_hz, 28.07, 0.01);
  EXPECT_NEAR(m.phase_crossovers[0].gain_margin_db, -16.96, 0.01);  // conditionally stable
  EXPECT_NEAR(m.phase_crossovers[1].frequency_hz, 321.8, 0.1);
  EXPECT_NEAR(m.phase_crossovers[1].gain_margin_db, 2.53, 0.01);
  EXPECT_NEAR(m.phase_crossovers[2].frequency_hz, 1066.0, 1.0);
  EXPECT_NEAR(m.phase_crossovers[2].gain_margin_db, 22.6, 0.05);
}

TEST(FengPiezo, NominalPlantHasThePrintedNmpPairAndResonances) {
  const AxisModel axis = feng_piezo();
  const Eigen::VectorXcd z = transmission_zeros(axis.plant);
  int outside = 0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (std::abs(z(i)) > 1.0) {
      ++outside;
      EXPECT_NEAR(std::abs(z(i)), std::sqrt(5.045), 1e-8);
    }
  }
  EXPECT_EQ(outside, 2);
  EXPECT_TRUE(axis.plant.is_stable());
  // Lightly damped resonance at 212 Hz: |P| peaks there, anti-resonance dip at 160 Hz.
  const Eigen::VectorXcd H = axis.plant.frequency_response_siso((Eigen::VectorXd(3) << 100.0, 160.0, 212.0).finished());
  EXPECT_GT(std::abs(H(2)), 30.0 * std::abs(H(0)));
  EXPECT_LT(std::abs(H(1)), 0.05 * std::abs(H(0)));
  // The true plant differs (gain and resonance).
  const Eigen::VectorXcd Ht = axis.simulator.plant.frequency_response_siso(Eigen::VectorXd::Constant(1, 1.0));
  EXPECT_NEAR(std::abs(Ht(0)) / std::abs(axis.plant.frequency_response_siso(Eigen::VectorXd::Constant(1, 1.0))(0)), 1.10, 1e-3);
}

struct LoopTarget {
  const char* name;
  double bandwidth_min_hz, bandwidth_max_hz, min_phase_margin_deg, min_gain_margin_db;
};

class PresetLoops : public ::testing::TestWithParam<LoopTarget> {};

TEST_P(PresetLoops, FeedbackIsStableAndMeetsItsStatedCrossoverAndMargins) {
  const LoopTarget target = GetParam();
  const AxisModel axis = make_preset(target.name);
  // 4000 grid points (crossings are refined by bisection on the loop itself).
  const LoopAnalysis nominal = analyze_loop(axis.plant, axis.feedback, 0.1, 0.0, 4000);
  EXPECT_TRUE(nominal.closed_loop_stable);
  const LoopAnalysis truth = analyze_loop(axis.simulator.plant, axis.feedback, 0.1, 0.0, 4000);
  EXPECT_TRUE(truth.closed_loop_stable) << "the virtual stage must be stable too";
  for (const SisoMargins& m : nominal.channels) {
    EXPECT_GE(m.bandwidth_hz(), target.bandwidth_min_hz);
    EXPECT_LE(m.bandwidth_hz(), target.bandwidth_max_hz);
    EXPECT_GE(m.phase_margin_deg(), target.min_phase_margin_deg);
    for (const PhaseCrossover& pc : m.phase_crossovers) {
      if (pc.frequency_hz > m.bandwidth_hz()) {
        EXPECT_GE(pc.gain_margin_db, target.min_gain_margin_db) << "at " << pc.frequency_hz << " Hz";
      }
    }
  }
}

// The figures each preset states (docs/presets.md): dai 176 Hz / 44.5° / 2.5 dB (the authors'
// controller), feng ~20 Hz, boeren ~2 Hz below the 16.3 Hz anti-resonance, bristow ~40 Hz.
INSTANTIATE_TEST_SUITE_P(All, PresetLoops,
                         ::testing::Values(LoopTarget{"dai-double-mass", 175.0, 177.0, 44.0, 2.5},
                                           LoopTarget{"feng-piezo", 15.0, 25.0, 60.0, 10.0},
                                           LoopTarget{"boeren-two-mass", 1.5, 2.5, 30.0, 10.0},
                                           LoopTarget{"bristow-pkm", 35.0, 45.0, 50.0, 6.0}));

TEST(BoerenTwoMass, AntiResonanceAndResonanceAtTheStatedFrequencies) {
  // Collocated: |P| dips at 16.3 Hz and peaks at 29.3 Hz relative to the rigid-body line 1/(J ω²).
  const AxisModel axis = boeren_two_mass();
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(2000, 10.0, 40.0);
  const Eigen::VectorXcd H = axis.plant.frequency_response_siso(f);
  Eigen::Index imin = 0, imax = 0;
  Eigen::VectorXd scaled(f.size());
  for (Eigen::Index i = 0; i < f.size(); ++i) scaled(i) = std::abs(H(i)) * f(i) * f(i);
  scaled.minCoeff(&imin);
  scaled.maxCoeff(&imax);
  EXPECT_NEAR(f(imin), 16.3, 0.1);
  EXPECT_NEAR(f(imax), 29.3, 0.2);
  EXPECT_DOUBLE_EQ(axis.simulator.noise_std(0), 0.002);
}

TEST(BristowPkm, CoupledAndTheModelErrorLimitsLearningToAFewHundredHertz) {
  const AxisModel axis = bristow_pkm();
  ASSERT_EQ(axis.plant.inputs(), 3);
  ASSERT_EQ(axis.plant.outputs(), 3);
  // Strong static coupling: off-diagonal DC gains are a sizeable fraction of the diagonal.
  const Eigen::MatrixXd G0 = axis.plant.dc_gain();
  EXPECT_GT(std::abs(G0(0, 1)) / std::abs(G0(0, 0)), 0.3);
  // Seed 002 eq. 5 with Q = 1 and L = P̂^{-1} (P = S G, parallel): the condition
  // σ̄(I − P̂^{-1} P) < 1 first fails at a finite frequency of a few hundred Hz.
  const LoopSystems nom = loop_systems(axis.plant, axis.feedback);
  const LoopSystems tru = loop_systems(axis.simulator.plant, axis.feedback);
  double boundary = -1;
  for (double f = 5.0; f < 2000.0 && boundary < 0; f *= 1.005) {
    const auto z = axis.plant.time_base().frequency_point(f);
    const Eigen::MatrixXcd Pn = nom.process_sensitivity.evaluate(z), Pt = tru.process_sensitivity.evaluate(z);
    const Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(3, 3) - Pn.inverse() * Pt;
    if (Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()(0) >= 1.0) boundary = f;
  }
  EXPECT_GT(boundary, 200.0);
  EXPECT_LT(boundary, 600.0);
}

TEST(Presets, UnknownNameIsRejectedWithTheKnownNames) {
  EXPECT_TRUE(testing::throws_invalid([] { make_preset("nope"); }, "preset", "dai-double-mass"));
  for (const auto& name : preset_names()) EXPECT_EQ(make_preset(name).name, name);
}

}  // namespace
}  // namespace fftune
