// The deltaf_search job: a known ΔF filter recovered on top of a base controller, its ranges
// validated, the explicit form, and the residual a base controller leaves.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

TEST_F(FfApiTest, DeltaFSearchRecoversAKnownFilterOnTopOfABaseController) {
  const int base = pipeline_controller("basis");
  Json sig = signals(t1_);
  const std::vector<double> x = doubles(sig["snap"]);
  const std::size_t N = x.size();
  // t = z^3 (b0 + b1 z^-1) / (1 - 0.6 z^-1) snap, run here from zero state (the reference starts
  // at rest, so the forward shift loses nothing).
  const double b0 = 1e-7, b1 = -0.5e-7, pole = 0.6;
  const std::size_t shift = 3;
  std::vector<double> w(N), delta(N, 0.0);
  for (std::size_t k = 0; k < N; ++k) w[k] = b0 * x[k] + (k ? b1 * x[k - 1] + pole * w[k - 1] : 0.0);
  for (std::size_t i = 0; i + shift < N; ++i) delta[i] = w[i + shift];
  // The target is a learned signal whole: the base's feedforward plus what it leaves (delta); on a
  // base controller ΔF fits the residual.
  const auto without = body_json(d().post_json(id_path("controllers", base, "/feedforward"), {{"reference_id", t1_}}));
  const std::vector<double> uo = doubles(without["u_ff"]);
  ASSERT_EQ(uo.size(), N);
  std::vector<double> target(N);
  for (std::size_t k = 0; k < N; ++k) target[k] = uo[k] + delta[k];
  Json job = succeeded("deltaf_search", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target}, {"base_controller_id", base},
                                                {"d", {0, 6}}, {"m", {0, 3}}, {"n", {0, 3}}});
  Json& r = job["result"];
  ASSERT_TRUE(r["best"].is_object()) << r.dump().substr(0, 1000);
  EXPECT_TRUE(r["best"]["stable"].get<bool>());
  EXPECT_LT(r["best"]["fit_error"].get<double>(), 1e-6 * rms(delta));
  EXPECT_NE(r["fitted"].get<std::string>().find("minus controller " + std::to_string(base)), std::string::npos) << r["fitted"];
  EXPECT_EQ(r["candidates_evaluated"], 7 * 4 * 4);
  EXPECT_EQ(r["per_d"].size(), 7u);
  ASSERT_TRUE(r.contains("controller_id"));
  Json c = get(id_path("controllers", r["controller_id"]));
  EXPECT_EQ(c["kind"], "basis+deltaf");
  EXPECT_EQ(c["provenance"]["base_controller_id"], base);
  EXPECT_EQ(c["provenance"]["job_id"], job["id"]);
  Json base_def = get(id_path("controllers", base))["definition"]["basis"];
  EXPECT_EQ(c["definition"]["basis"]["coefficients"], base_def["coefficients"]);
  EXPECT_EQ(c["definition"]["deltaf"]["input"], "snap");
  // On the rig it adds ΔF's output to the base's: u(basis + ΔF) − u(basis) = delta, so
  // u(basis + ΔF) = the target.
  const auto with = body_json(d().post_json(id_path("controllers", c["id"], "/feedforward"), {{"reference_id", t1_}}));
  const std::vector<double> uw = doubles(with["u_ff"]);
  ASSERT_EQ(uw.size(), N);
  double worst = 0.0;
  for (std::size_t k = 0; k < N; ++k) worst = std::max(worst, std::abs(uw[k] - uo[k] - delta[k]));
  EXPECT_LT(worst, 1e-6 * max_abs(delta));
  for (auto& name : r["plots"]) EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/" + name.get<std::string>() + ".png")))) << name;
  // Without a base controller: the search only, nothing stored.
  const int before = controller_total(dai_);
  Json plain = succeeded("deltaf_search", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", delta}, {"d", {2, 4}}, {"m", {0, 2}}, {"n", {0, 2}}});
  EXPECT_FALSE(plain["result"].contains("controller_id"));
  EXPECT_EQ(controller_total(dai_), before);
}

TEST_F(FfApiTest, DeltaFSearchRangesAreValidated) {
  const std::vector<double> target(get(id_path("references", t1_))["length"].get<std::size_t>(), 1e-3);
  const Json p = {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target}};
  const int deltaf_controller = pipeline_controller("basis+deltaf");  // before counting the jobs
  auto with = [&](const std::string& key, const Json& value) {
    Json q = p;
    q[key] = value;
    return d().post_json("/api/v1/jobs", {{"kind", "deltaf_search"}, {"params", q}});
  };
  const int jobs = job_total();
  EXPECT_TRUE(is_problem(with("d", {5, 2}), 400, "params.d"));
  EXPECT_TRUE(is_problem(with("m", {3}), 400, "params.m"));
  EXPECT_TRUE(is_problem(with("n", {0.5, 2}), 400, "params.n"));
  EXPECT_TRUE(is_problem(with("m", {0, 61}), 400, "params.m"));
  EXPECT_TRUE(is_problem(with("n", {-1, 3}), 400, "params.n"));
  EXPECT_TRUE(is_problem(with("d", {0, 2000}), 400, "params.d"));  // |d| ≥ N/4
  EXPECT_TRUE(is_problem(with("input_kind", "jerk"), 400, "params.input_kind"));
  EXPECT_TRUE(is_problem(with("unstable", "maybe"), 400, "params.unstable"));
  EXPECT_TRUE(is_problem(with("base_controller_id", 987654), 422, "params.base_controller_id"));
  EXPECT_TRUE(is_problem(with("base_controller_id", deltaf_controller), 400, "params.base_controller_id"));
  EXPECT_EQ(job_total(), jobs);
  // Negative d (a delay) is allowed.
  const auto delayed = with("d", {-2, 2});
  ASSERT_EQ(delayed->status, 202) << delayed->body;
  EXPECT_EQ(get(id_path("jobs", body_json(delayed)["id"], "?wait=60"))["status"], "succeeded");
}

TEST_F(FfApiTest, DeltaFSearchTakesExplicitTargetAndInputArraysAsDesigned) {
  const std::vector<double> x = doubles(signals(t1_)["snap"]);
  std::vector<double> target(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) target[k] = 1e-7 * x[k];
  Json job = succeeded("deltaf_search", {{"target", target}, {"input", x}, {"sample_time", 2e-4}, {"d", {0, 2}}, {"m", {0, 2}}, {"n", {0, 2}}});
  ASSERT_TRUE(job["result"]["best"].is_object());
  EXPECT_LT(job["result"]["best"]["fit_error"].get<double>(), 1e-9 * max_abs(target));
  // An input that is not the reference's snap must be the one fitted, or refused.
  const auto ignored = d().post_json("/api/v1/jobs", {{"kind", "deltaf_search"},
                                                      {"params", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target}, {"input", {1.0, 2.0}}}}});
  EXPECT_TRUE(is_problem(ignored, 400, "params.input"));
}

// ΔF on top of a basis controller fits what the basis leaves (issue 21: it fitted the whole ILC
// signal and stored a controller 3.6 × worse than the basis alone), and an ILC session learns on
// top of a stored controller (it answered 422 "candidate controllers are not stored yet").
TEST_F(FfApiTest, DeltaFOnABaseControllerFitsItsResidualAndIlcLearnsOnTopOfIt) {
  // Seed 000's first phase by hand: learn on trajectory one, fit acc/jerk/snap.
  const Json s = body_json(d().post_json(id_path("axes", dai_, "/ilc-sessions"), {{"reference_id", t1_}}));
  const int session = s["id"];
  ASSERT_EQ(succeeded("ilc_run", {{"session_id", session}, {"iterations", 8}})["status"], "succeeded");
  const int base = succeeded("ff_fit", {{"ilc_session_id", session}})["result"]["controller_id"];
  const auto evaluated = [&](int controller) {
    return succeeded("evaluate", {{"controller_id", controller}, {"reference_ids", {t1_}}})["result"]["evaluations"][0]["rms"].get<double>();
  };
  const double base_rms = evaluated(base);
  // ΔF on the whole learned signal, with the base: the residual is what is fitted.
  const Json on_base = succeeded("deltaf_search", {{"ilc_session_id", session}, {"base_controller_id", base}});
  EXPECT_NE(on_base["result"]["fitted"].get<std::string>().find("minus controller " + std::to_string(base)), std::string::npos)
      << on_base["result"]["fitted"];
  ASSERT_TRUE(on_base["result"].contains("controller_id")) << on_base.dump().substr(0, 400);
  EXPECT_LT(evaluated(on_base["result"]["controller_id"]), base_rms);
  // An ILC session on top of the base learns the residual; ΔF of its signal says so and helps too.
  const auto created = d().post_json(id_path("axes", dai_, "/ilc-sessions"), {{"reference_id", t1_}, {"base_controller_id", base}});
  ASSERT_EQ(created->status, 201) << created->body;
  const int residual = body_json(created)["id"];
  const Json ff0 = get(id_path("ilc-sessions", residual, "/feedforward"));
  const Json base_ff = body_json(d().post_json(id_path("controllers", base, "/feedforward"), {{"reference_id", t1_}}));
  EXPECT_EQ(ff0["u_ff"], base_ff["u_ff"]);  // iteration 0: the base alone
  succeeded("ilc_run", {{"session_id", residual}, {"iterations", 5}});
  const Json learned = get(id_path("ilc-sessions", residual));
  EXPECT_LT(learned["history"].back()["rms"].get<double>(), base_rms);
  const Json residual_fit = succeeded("deltaf_search", {{"ilc_session_id", residual}, {"base_controller_id", base}});
  EXPECT_NE(residual_fit["result"]["fitted"].get<std::string>().find("ran on top of controller " + std::to_string(base)), std::string::npos)
      << residual_fit["result"]["fitted"];
  ASSERT_TRUE(residual_fit["result"].contains("controller_id"));
  EXPECT_LT(evaluated(residual_fit["result"]["controller_id"]), base_rms);
  std::printf("[ residual ] base %.3g m rms; basis + ΔF on the residual %.3g m (session without base), %.3g m (session on the base)\n", base_rms,
              evaluated(on_base["result"]["controller_id"]), evaluated(residual_fit["result"]["controller_id"]));
  // simulate runs a stored controller too (it answered 422 "not stored yet"): an evaluation, source sim.
  const auto simulated = d().post_json(id_path("axes", dai_, "/simulate"), {{"reference_id", t1_}, {"controller_id", base}});
  ASSERT_EQ(simulated->status, 201) << simulated->body;
  const Json sim_trial = body_json(simulated);
  EXPECT_EQ(sim_trial["applied"]["controller_id"], base);
  EXPECT_NEAR(sim_trial["metrics"]["rms"].get<double>(), base_rms, 0.5 * base_rms);
  const Json evaluations = get(id_path("axes", dai_, "/evaluations"));
  EXPECT_EQ(evaluations["items"].back()["trial_id"], sim_trial["id"]);
  EXPECT_EQ(evaluations["items"].back()["source"], "sim");
  // The base must exist and be on the session's axis.
  EXPECT_TRUE(is_problem(d().post_json(id_path("axes", dai_, "/ilc-sessions"), {{"reference_id", t1_}, {"base_controller_id", 987654}}), 422,
                         "base_controller_id"));
  EXPECT_TRUE(is_problem(d().post_json(id_path("axes", feng_, "/ilc-sessions"), {{"reference_id", tri1_}, {"base_controller_id", base}}), 400,
                         "base_controller_id"));
}

}  // namespace
}  // namespace fftune::testing
