// The compare job (seed 003 Tables 1–2): RMS and max per method and iteration, its methods checked
// at submission.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

TEST_F(FfApiTest, CompareOnFengPiezoGivesRmsAndMaxPerMethodAndIteration) {
  const std::vector<std::string> methods{"zpetc", "noilc", "mdi_ls", "basis_ls"};
  Json job = succeeded("compare", {{"axis_id", feng_},
                                         {"methods", methods},
                                         {"schedule", {{{"reference_id", tri1_}, {"iterations", 3}}, {{"reference_id", tri2_}, {"iterations", 3}}}}});
  Json& r = job["result"];
  EXPECT_EQ(r["methods"], Json(methods));
  ASSERT_EQ(r["iterations"].size(), 6u);
  const std::set<std::string> expected(methods.begin(), methods.end());
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    Json& row = r["iterations"][i];
    EXPECT_EQ(row["reference_id"], i < 3 ? tri1_ : tri2_);
    if (i > 0) {
      EXPECT_GT(row["iteration"].get<int>(), r["iterations"][i - 1]["iteration"].get<int>());
    }
    for (const char* what : {"rms", "max"}) {
      std::set<std::string> keys;
      for (const auto& [k, v] : row[what].items()) {
        keys.insert(k);
        ASSERT_TRUE(v.is_number()) << what << " " << k << ": " << v;
        EXPECT_TRUE(std::isfinite(v.get<double>()) && v.get<double>() >= 0.0) << what << " " << k;
      }
      EXPECT_EQ(keys, expected) << what;
    }
    for (const auto& m : methods) EXPECT_LE(row["rms"][m].get<double>(), row["max"][m].get<double>()) << m;
    // Every method within the piezo amplifier's ±5 V, NOILC included (its wu chosen for it).
    for (const auto& m : methods) {
      EXPECT_LT(row["max_u"][m].get<double>(), 5.0) << m;
      EXPECT_EQ(row["saturated_samples"][m], 0) << m;
    }
  }
  EXPECT_EQ(r["noilc_weights"]["chosen_within_range"], true);
  EXPECT_GT(r["noilc_weights"]["wu"].get<double>(), 0.0);
  EXPECT_EQ(r["noilc_weights"]["within"], true);
  // Learning on a repeated reference lowers NOILC's error; MDI-LS (seed 003 Table 1) ends far below feedback alone.
  EXPECT_LT(r["iterations"][2]["rms"]["noilc"].get<double>(), r["iterations"][0]["rms"]["noilc"].get<double>());
  EXPECT_LT(r["iterations"][5]["rms"]["mdi_ls"].get<double>(), 0.1 * r["iterations"][0]["rms"]["mdi_ls"].get<double>());
  // Controllers for the methods that have one (NOILC learns a signal, not a controller).
  for (const char* m : {"zpetc", "mdi_ls", "basis_ls"}) {
    ASSERT_TRUE(r["controller_ids"].contains(m)) << r["controller_ids"];
    EXPECT_EQ(get(id_path("controllers", r["controller_ids"][m]))["axis_id"], feng_);
  }
  EXPECT_FALSE(r["controller_ids"].contains("noilc"));
  for (const char* plot : {"iterations", "errors", "bode"}) EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], std::string("/plots/") + plot + ".png")))) << plot;
}

TEST_F(FfApiTest, CompareRefusesUnknownOrRepeatedMethodsAtSubmission) {
  const int feng_controllers = controller_total(feng_);
  const int jobs = job_total();
  const Json schedule = {{{"reference_id", tri1_}, {"iterations", 1}}};
  const auto unknown = d().post_json("/api/v1/jobs", {{"kind", "compare"},
                                                      {"params", {{"axis_id", feng_}, {"methods", {"zpetc", "telepathy"}}, {"schedule", schedule}}}});
  EXPECT_TRUE(is_problem(unknown, 400, "params.methods"));
  EXPECT_NE(body_json(unknown).value("detail", "").find("telepathy"), std::string::npos) << unknown->body;
  const auto repeated = d().post_json("/api/v1/jobs", {{"kind", "compare"},
                                                       {"params", {{"axis_id", feng_}, {"methods", {"zpetc", "zpetc"}}, {"schedule", schedule}}}});
  EXPECT_TRUE(is_problem(repeated, 400, "params.methods"));
  EXPECT_EQ(job_total(), jobs);
  EXPECT_EQ(controller_total(feng_), feng_controllers);
}

// DESIGN.md "Result fields other programs rely on" names these; the code differs. The lead decides
// whether the code or the design changes; until then they are skipped, not deleted.
TEST_F(FfApiTest, CompareAcceptsEveryMethodTheDesignNames) {
  const std::vector<std::string> methods{"zpetc", "zmetc", "nmpzitc", "noilc", "basis", "iv", "mdi", "ilc"};
  Json job = succeeded("compare", {{"axis_id", feng_}, {"methods", methods}, {"schedule", {{{"reference_id", tri1_}, {"iterations", 2}}}}});
  ASSERT_EQ(job["result"]["iterations"].size(), 2u);
  for (const auto& m : methods) EXPECT_TRUE(job["result"]["iterations"][1]["rms"].contains(m)) << m;
}

}  // namespace
}  // namespace fftune::testing
