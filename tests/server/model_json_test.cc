// Models in JSON parsed without a daemon (server/json/model_json.h): the inputs fuzz_model_json
// found (fuzz/model_json_fuzz.cc, docs/reliability.md "Fuzzing").
#include "server/json/model_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "server/http/problem.h"

namespace fftune::server {
namespace {

constexpr double kT = 2e-4;

/// The ApiError's status, field and detail, or "accepted".
std::string refusal(const std::string& model) {
  try {
    model_from_json(Json::parse(model), kT, "plant", InputLimits{});
  } catch (const ApiError& e) {
    return std::to_string(e.status()) + " " + e.field() + ": " + e.what();
  }
  return "accepted";
}

// fuzz_model_json's input (fuzz/regressions/model_json/ss_empty_rows.json): empty rows of C were
// copied into a 3 × 0 matrix through a null pointer (UBSan: pointer overflow in Eigen's row()).
TEST(ModelJson, MatrixWithEmptyRowsThenAFullOneIsRefusedNamingTheRow) {
  EXPECT_EQ(refusal(R"({"type":"ss","A":[[0,1],[-100,-2]],"B":[[0,0],[1,1]],"C":[[],[],[0,1]],"D":[[0,0],[0,0]]})"),
            "400 plant.C[2]: has 2 entries but row 0 has 0");
}

TEST(ModelJson, MatrixOfEmptyRowsIsReadAsNoColumns) {
  // C as 2 × 0 against A's 2 states: refused by the state-space check, not by the reader.
  EXPECT_EQ(refusal(R"({"type":"ss","A":[[0.5,0],[0,0.5]],"B":[[1],[1]],"C":[[],[]],"D":[[0],[0]]})").rfind("400 plant.C", 0), 0u);
}

// fuzz_model_json's timeout (fuzz/regressions/model_json/tf_delay_674_samples.json): a third-order
// tf behind 674 samples of delay realized to 677 states, and making that minimal (O(n³)) took
// 0.74 s in Release and over two minutes in the sanitized fuzz build; 1000 samples took 2.9 s.
// The order limit now counts the states the delays add.
TEST(ModelJson, DelaysCountTowardsTheModelOrderLimit) {
  EXPECT_EQ(refusal(R"({"type":"tf","num":[0.2,2.05],"den":[1,-11000.5,0,7],"delay_samples":674})").rfind("400 plant.delay_samples: ", 0), 0u);
  EXPECT_EQ(refusal(R"({"type":"tf","num":[0.2,2.05],"den":[1,-1.9,0.905,0],"delay_samples":198})"),
            "400 plant.delay_samples: the model with its delay has 201 states (3 + 198 per input); at most 200");
  EXPECT_EQ(refusal(R"({"type":"tf","num":[0.2,2.05],"den":[1,-1.9,0.905,0],"delay_samples":197})"), "accepted");
  // A continuous delay adds its Padé order's states.
  EXPECT_EQ(refusal(R"({"type":"tf","domain":"s","num":[1],"den":[1,0,0],"delay_s":0.001,"pade_order":10})"), "accepted");
  Json den = Json::array({1.0});
  for (int i = 0; i < 195; ++i) den.push_back(0.0);
  den.push_back(1.0);  // order 196
  EXPECT_EQ(refusal(Json({{"type", "tf"}, {"domain", "s"}, {"num", {1.0}}, {"den", den}, {"delay_s", 1e-3}, {"pade_order", 5}}).dump()),
            "400 plant.delay_s: the model with its delay has 201 states (196 + 5 per input); at most 200");
  // Two inputs: each delayed sample is one state per input.
  EXPECT_EQ(refusal(R"({"type":"ss","A":[[0.5]],"B":[[1,1]],"C":[[1]],"D":[[0,0]],"delay_samples":100})"),
            "400 plant.delay_samples: the model with its delay has 201 states (1 + 100 per input); at most 200");
}

// The limit's edge: a 200th-order tf is accepted and shown; 201st order is refused. The poles of
// 1/(z²⁰⁰ + 0.5) are the 200 roots of −0.5, all of magnitude 0.5^{1/200}.
TEST(ModelJson, TheLargestModelTheLimitAllowsIsAcceptedAndShown) {
  Json model = {{"type", "tf"}, {"num", {1.0}}, {"den", Json::array()}};
  model["den"].push_back(1.0);
  for (int i = 0; i < 199; ++i) model["den"].push_back(0.0);
  model["den"].push_back(0.5);
  const StateSpace sys = model_from_json(model, kT, "plant", InputLimits{});
  ASSERT_EQ(sys.states(), 200);
  const Json shown = model_to_json(sys);
  ASSERT_EQ(shown["poles"].size(), 200u);
  for (const auto& p : shown["poles"]) EXPECT_NEAR(std::hypot(p[0].get<double>(), p[1].get<double>()), std::pow(0.5, 1.0 / 200), 1e-9);
  model["den"].push_back(0.0);
  EXPECT_EQ(refusal(model.dump()).rfind("400 plant.den", 0), 0u) << refusal(model.dump());
}

// A tf_matrix is realized entry by entry before it is made minimal: the limit is on the sum.
TEST(ModelJson, ATfMatrixIsLimitedByTheStatesOfItsEntriesSummed) {
  const std::string e = R"({"type":"tf","num":[1],"den":[1,-0.5],"delay_samples":60})";  // 61 states
  const std::string row = "[" + e + "," + e + "]";
  EXPECT_EQ(refusal(R"({"type":"tf_matrix","entries":[)" + row + "," + row + "]}"),
            "400 plant.entries[1][1]: the entries up to this one realize to 244 states (their orders and delay_samples summed); at "
            "most 200 (give a MIMO model of higher order as \"ss\")");
  const std::string small = R"({"type":"tf","num":[1],"den":[1,-0.5],"delay_samples":40})";  // 41 states
  const std::string small_row = "[" + small + "," + small + "]";
  EXPECT_EQ(refusal(R"({"type":"tf_matrix","entries":[)" + small_row + "," + small_row + "]}"), "accepted");
}

bool all_finite(const Json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const auto& item : j) {
      if (!all_finite(item)) return false;
    }
  }
  return true;
}

// Every input in fuzz/regressions/model_json/ goes the fuzzer's way (model_from_json, then the
// display form GET /axes/{id} shows): refused with a 4xx, accepted and shown with finite
// numbers, or accepted with no reliable factored form (NumericalFailure: a 422). The two
// tf_*zeros_not_conjugate inputs (a pole near 3·10⁴ behind a delay) threw InvalidArgument out of
// to_zpk: a wrong relative degree, and a conjugate pair of spurious zeros cut in half; so did
// tf_subnormal_gain_zeros_not_conjugate (gain 1e-309), whose QZ values were not even paired.
TEST(ModelJson, EveryFuzzRegressionIsRefusedOrShownFinite) {
  const auto dir = std::filesystem::path(FFTUNE_SOURCE_DIR) / "fuzz" / "regressions" / "model_json";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().filename().string());
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream body;
    body << in.rdbuf();
    ++files;
    StateSpace sys = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1), TimeBase::discrete(kT));
    try {
      sys = model_from_json(Json::parse(body.str()), kT, "plant", InputLimits{});
    } catch (const ApiError& e) {
      EXPECT_TRUE(e.status() == 400 || e.status() == 422) << e.status() << " " << e.what();
      continue;
    }
    try {
      const Json shown = model_to_json(sys);
      EXPECT_TRUE(all_finite(shown)) << shown.dump();
    } catch (const NumericalFailure&) {
      // No reliable factored form: POST/PATCH /axes answer 422 naming the model, nothing stored
      // (AxesApi.AModelThatCannotBeShownIsRefusedBeforeAnythingIsStored).
    }
  }
  EXPECT_GE(files, 3);
}

}  // namespace
}  // namespace fftune::server
