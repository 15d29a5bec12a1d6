// The ff_fit job: acc/jerk/snap fitted to an ILC session's signal or an explicit target, against
// exact coefficients of a synthetic target.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

TEST_F(FfApiTest, FfFitOfAnIlcSessionSignalGivesABasisController) {
  const auto created = d().post_json(id_path("axes", dai_, "/ilc-sessions"), {{"reference_id", t1_}, {"algorithm", "tc_inversion"}});
  ASSERT_EQ(created->status, 201) << created->body;
  const int session = body_json(created)["id"];
  const auto run = d().post_json(id_path("ilc-sessions", session, "/run"), {{"iterations", 4}});
  ASSERT_EQ(run->status, 202) << run->body;
  ASSERT_EQ(get(id_path("jobs", body_json(run)["job_id"], "?wait=60"))["status"], "succeeded");
  ASSERT_EQ(get(id_path("ilc-sessions", session))["iteration"], 4);

  Json job = succeeded("ff_fit", {{"ilc_session_id", session}});
  Json& r = job["result"];
  ASSERT_TRUE(r.contains("controller_id")) << r;
  // The learned signal of seed 000's dai is the plant's inverse: ≈ 25 kg, as the pipeline found.
  EXPECT_NEAR(r["coefficients"]["acceleration"].get<double>(), kNumpyAcceleration, 0.01 * kNumpyAcceleration);
  EXPECT_LT(r["residual_rms"].get<double>(), r["target_rms"].get<double>());
  Json c = get(id_path("controllers", r["controller_id"]));
  EXPECT_EQ(c["kind"], "basis");
  EXPECT_EQ(c["provenance"]["ilc_session_id"], session);
  EXPECT_EQ(c["provenance"]["iteration"], 4);
  EXPECT_EQ(c["provenance"]["job_id"], job["id"]);
  EXPECT_DOUBLE_EQ(c["fit_error"].get<double>(), r["residual_rms"].get<double>());
  EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/basis_fit.png"))));
  // An earlier iteration by name.
  Json early = succeeded("ff_fit", {{"ilc_session_id", session}, {"iteration", 2}});
  EXPECT_EQ(get(id_path("controllers", early["result"]["controller_id"]))["provenance"]["iteration"], 2);
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "ff_fit"}, {"params", {{"ilc_session_id", session}, {"iteration", 9}}}}), 400,
                         "params.iteration"));
}

TEST_F(FfApiTest, FfFitRecoversTheExactCoefficientsOfASyntheticTarget) {
  Json sig = signals(t1_);
  const std::vector<double> acc = doubles(sig["acceleration"]), jerk = doubles(sig["jerk"]), snap = doubles(sig["snap"]);
  std::vector<double> target(acc.size());
  for (std::size_t k = 0; k < acc.size(); ++k) target[k] = 2.0 * acc[k] + 3.0 * snap[k];
  Json job = succeeded("ff_fit", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target}, {"sample_time", 2e-4}});
  Json& r = job["result"];
  EXPECT_NEAR(r["coefficients"]["acceleration"].get<double>(), 2.0, 2e-9);
  EXPECT_NEAR(r["coefficients"]["snap"].get<double>(), 3.0, 3e-9);
  EXPECT_LE(std::abs(r["coefficients"]["jerk"].get<double>()) * max_abs(jerk), 1e-9 * max_abs(target));
  EXPECT_LE(r["residual_rms"].get<double>(), 1e-9 * rms(target));
  Json c = get(id_path("controllers", r["controller_id"]));
  EXPECT_EQ(c["kind"], "basis");
  EXPECT_EQ(c["provenance"]["reference_id"], t1_);
  EXPECT_EQ(c["definition"]["basis"]["terms"], Json({"acceleration", "jerk", "snap"}));
  // Other terms by name; velocity is 0 in this target.
  Json with_velocity = succeeded("ff_fit", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target},
                                                  {"terms", {"velocity", "acceleration", "snap"}}});
  EXPECT_NEAR(with_velocity["result"]["coefficients"]["acceleration"].get<double>(), 2.0, 2e-9);
  EXPECT_NEAR(with_velocity["result"]["coefficients"]["snap"].get<double>(), 3.0, 3e-9);
  EXPECT_FALSE(with_velocity["result"]["coefficients"].contains("jerk"));
}

}  // namespace
}  // namespace fftune::testing
