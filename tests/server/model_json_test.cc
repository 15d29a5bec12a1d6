// Models in JSON parsed without a daemon (server/json/model_json.h): the inputs fuzz_model_json
// found (fuzz/model_json_fuzz.cc, docs/reliability.md "Fuzzing").
#include "server/json/model_json.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fftune::server
