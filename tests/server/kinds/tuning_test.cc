// The iv_tuning and mdi_ilc jobs on the piezo (seed 001 and seed 003 Procedure 1).
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

TEST_F(FfApiTest, IvTuningOnFengPiezoRunsTheWholeSchedule) {
  Json job = succeeded("iv_tuning", {{"axis_id", feng_},
                                           {"schedule", {{{"reference_id", tri1_}, {"iterations", 4}}, {{"reference_id", tri2_}, {"iterations", 3}}}},
                                           {"terms", {"position", "velocity", "acceleration"}}});  // the piezo has static gain
  Json& r = job["result"];
  ASSERT_EQ(r["history"].size(), 7u);
  EXPECT_EQ(r["status"], "completed");
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(r["history"][i]["reference_id"], i < 4 ? tri1_ : tri2_) << i;
    EXPECT_EQ(r["history"][i]["theta"].size(), 3u);
  }
  EXPECT_EQ(max_abs(doubles(r["history"][0]["theta"])), 0.0);  // task 0: feedback only
  ASSERT_EQ(r["theta"].size(), 3u);
  // θ_position ≈ 1 / the plant's static gain: far from zero.
  EXPECT_GT(r["theta"][0].get<double>(), 0.0);
  EXPECT_LT(r["final"]["rms"].get<double>(), 0.5 * r["history"][0]["rms"].get<double>());
  // Each update's uncertainty and its bootstrap: the first update's σ̂ is the preset's 1 nm sensor
  // noise (±30 %); later residuals also hold the error the basis cannot follow (the resonance),
  // so σ̂ only grows (conservative; measured 78–240 nm). Every bootstrap that stopped at M = 10 is
  // named in the warnings.
  ASSERT_EQ(r["updates"].size(), 7u);
  EXPECT_NEAR(r["updates"][0]["noise_std"].get<double>(), 1e-9, 0.3e-9);
  std::size_t stopped = 0;
  for (const Json& u : r["updates"]) {
    EXPECT_EQ(u["standard_errors"].size(), 3u);
    EXPECT_GT(u["noise_std"].get<double>(), 0.7e-9) << u;
    stopped += !u["bootstrap_converged"].get<bool>();
  }
  EXPECT_EQ(r["warnings"].size(), stopped);
  Json c = get(id_path("controllers", r["controller_id"]));
  EXPECT_EQ(c["kind"], "iv_basis");
  EXPECT_EQ(c["axis_id"], feng_);
  EXPECT_EQ(c["definition"]["basis"]["coefficients"], r["theta"]);
  EXPECT_EQ(c["evaluation_count"], 1);
  for (auto& name : r["plots"]) EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/" + name.get<std::string>() + ".png")))) << name;
  EXPECT_TRUE(is_png(d().get(id_path("controllers", c["id"], "/plots/bode.png"))));
}

// With seed 001's default basis (velocity … snap: zero static gain) the piezo's tuning diverges
// (docs/reproductions.md: ≈ 5 µm): the job fails, in the user's words, names the missing term,
// and stores no controller (it reported "succeeded" with an all-zero controller before).
TEST_F(FfApiTest, IvTuningWithoutAPositionTermOnThePiezoSaysWhatIsMissing) {
  const std::size_t controllers = body_json(d().get(id_path("axes", feng_, "/controllers")))["total"];
  const auto submitted = d().post_json("/api/v1/jobs", {{"kind", "iv_tuning"}, {"params", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 6}}}});
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const Json job = body_json(d().get("/api/v1/jobs/" + std::to_string(body_json(submitted)["id"].get<int>()) + "?wait=60"));
  ASSERT_EQ(job["status"], "failed") << job.dump().substr(0, 400);
  const std::string error = job["error"];
  EXPECT_NE(error.find("the tuning diverged: task "), std::string::npos) << error;
  EXPECT_NE(error.find("add \"position\" to terms"), std::string::npos) << error;
  EXPECT_NE(error.find("no controller was stored"), std::string::npos) << error;
  EXPECT_EQ(error.find("()"), std::string::npos) << error;  // no internal function's name
  EXPECT_EQ(body_json(d().get(id_path("axes", feng_, "/controllers")))["total"], controllers);
  // With the position term it is not diverged and names its terms. Position … acceleration: with
  // jerk as well the third task grows past 3 × the best in 3 of 30 noise realizations (the job id
  // seeds the stage's noise; this test's id depends on the tests before it), without it in 0 of 30.
  Json with = succeeded("iv_tuning", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 4}, {"terms", {"position", "velocity", "acceleration"}}});
  EXPECT_EQ(with["result"]["status"], "completed") << with["result"]["reason"];
  EXPECT_EQ(with["result"]["terms"], Json({"position", "velocity", "acceleration"}));
}

TEST_F(FfApiTest, MdiIlcLeastSquaresOnFengPiezoCutsTheErrorTenfold) {
  Json job = succeeded("mdi_ilc", {{"axis_id", feng_},
                                         {"schedule", {{{"reference_id", tri1_}, {"iterations", 3}}, {{"reference_id", tri2_}, {"iterations", 3}}}},
                                         {"estimator", "least_squares"}});
  Json& r = job["result"];
  ASSERT_EQ(r["history"].size(), 6u);
  EXPECT_EQ(r["status"], "completed");
  ASSERT_EQ(r["theta"].size(), 4u);  // default taps
  EXPECT_LT(r["final"]["rms"].get<double>(), 0.1 * r["history"][0]["rms"].get<double>());
  EXPECT_EQ(r["final"]["reference_id"], tri2_);
  Json c = get(id_path("controllers", r["controller_id"]));
  EXPECT_EQ(c["kind"], "mdi");
  EXPECT_EQ(c["definition"]["mdi"]["theta"], r["theta"]);
  EXPECT_EQ(c["provenance"]["estimator"], "least_squares");
  ASSERT_EQ(c["evaluations"].size(), 1u);
  EXPECT_DOUBLE_EQ(c["evaluations"][0]["rms"].get<double>(), r["final"]["rms"].get<double>());
  // The controller generalizes: its u_ff for the other triangle has that triangle's length.
  Json ff = body_json(d().post_json(id_path("controllers", c["id"], "/feedforward"), {{"reference_id", tri1_}}));
  EXPECT_EQ(ff["length"], get(id_path("references", tri1_))["length"]);
  for (auto& name : r["plots"]) EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/" + name.get<std::string>() + ".png")))) << name;
  // With the default estimator (instrumental variables) it runs as well.
  Json iv = succeeded("mdi_ilc", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 3}, {"taps", 3}});
  EXPECT_EQ(iv["result"]["history"].size(), 3u);
  EXPECT_EQ(iv["result"]["theta"].size(), 3u);
}

}  // namespace
}  // namespace fftune::testing
