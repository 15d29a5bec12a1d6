// The evaluate job: one trial per reference, the controller's evaluated RMS updated.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

TEST_F(FfApiTest, EvaluateStoresOneTrialPerReferenceAndUpdatesTheController) {
  const int id = pipeline_controller("basis");
  Json before = get(id_path("controllers", id));
  const int trials = trial_total(dai_);
  Json job = succeeded("evaluate", {{"controller_id", id}, {"reference_ids", {t1_, t2_}}});
  Json& r = job["result"];
  ASSERT_EQ(r["evaluations"].size(), 2u);
  EXPECT_EQ(trial_total(dai_), trials + 2);
  for (std::size_t i = 0; i < 2; ++i) {
    Json& e = r["evaluations"][i];
    EXPECT_EQ(e["reference_id"], i == 0 ? t1_ : t2_);
    Json trial = get(id_path("trials", e["trial_id"]));
    EXPECT_EQ(trial["applied"]["controller_id"], id);
    EXPECT_EQ(trial["reference_id"], e["reference_id"]);
    EXPECT_DOUBLE_EQ(trial["metrics"]["rms"].get<double>(), e["rms"].get<double>());
    EXPECT_DOUBLE_EQ(trial["metrics"]["max"].get<double>(), e["max"].get<double>());
    // The same controller on the same noise-free stage as the pipeline's "basis" row: the same error.
    for (auto& s : pipeline()["result"]["stages"]) {
      if (s["name"] == "basis" && s["reference_id"] == e["reference_id"]) {
        EXPECT_NEAR(e["rms"].get<double>(), s["rms"].get<double>(), 1e-6 * s["rms"].get<double>());
      }
    }
  }
  Json after = get(id_path("controllers", id));
  EXPECT_EQ(after["evaluation_count"], before["evaluation_count"].get<int>() + 2);
  ASSERT_EQ(after["evaluations"].size(), before["evaluations"].size() + 2);
  Json& newest = after["evaluations"].back();
  EXPECT_EQ(newest["trial_id"], r["evaluations"][1]["trial_id"]);
  EXPECT_EQ(newest["job_id"], job["id"]);
  EXPECT_DOUBLE_EQ(after["evaluated_rms"].get<double>(), r["evaluations"][1]["rms"].get<double>());
  EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/errors.png"))));
  // Validation: nothing stored.
  const int jobs = job_total();
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "evaluate"}, {"params", {{"controller_id", 987654}, {"reference_ids", {t1_}}}}}),
                         422, "params.controller_id"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "evaluate"}, {"params", {{"controller_id", id}, {"reference_ids", Json::array()}}}}),
                         400, "params.reference_ids"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "evaluate"}, {"params", {{"controller_id", id}, {"reference_ids", {t1_, tri1_}}}}}),
                         400, "params.reference_ids[1]"));
  EXPECT_EQ(job_total(), jobs);
  EXPECT_EQ(trial_total(dai_), trials + 2);
}

}  // namespace
}  // namespace fftune::testing
