// API tests of ILC sessions and the ILC job kinds against a real fftuned.
#include <gtest/gtest.h>

#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

const Json kTrajectoryOne = {{"name", "trajectory one"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.6},           {"acceleration", 30.0}, {"jerk", 2000.0},      {"snap", 6e6},
                             {"lead_in", 0.01},           {"dwell", 0.05}};

class IlcApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--workers 2");
    dai_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    pkm_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "pkm"}, {"preset", "bristow-pkm"}}))["id"];
    t1_ = body_json(daemon_->post_json("/api/v1/references", kTrajectoryOne))["id"];
    star_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "star"}, {"sample_time", 2.5e-4}, {"kind", "star"}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static int dai_, pkm_, t1_, star_;
  const Daemon& d() const { return *daemon_; }
  static std::string sessions(int axis) { return "/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions"; }
  Json wait_job(int id) const {
    const Json j = body_json(d().get("/api/v1/jobs/" + std::to_string(id) + "?wait=60"));
    EXPECT_EQ(j["status"], "succeeded") << j.dump();
    return j;
  }
};
Daemon* IlcApi::daemon_ = nullptr;
int IlcApi::dai_ = 0, IlcApi::pkm_ = 0, IlcApi::t1_ = 0, IlcApi::star_ = 0;

TEST_F(IlcApi, SimSessionOnDaiConvergesThroughARunJob) {
  const auto r = d().post_json(sessions(dai_), {{"reference_id", t1_}});
  ASSERT_EQ(r->status, 201) << r->body;
  const Json s = body_json(r);
  EXPECT_EQ(s["algorithm"], "tc_inversion");  // the default for a SISO parallel axis
  EXPECT_EQ(s["status"], "waiting_for_trial");
  const std::string path = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
  const auto run = d().post_json(path + "/run", {{"iterations", 3}});
  ASSERT_EQ(run->status, 202) << run->body;
  wait_job(body_json(run)["job_id"]);
  const Json after = body_json(d().get(path));
  EXPECT_EQ(after["iteration"], 3);
  ASSERT_EQ(after["history"].size(), 3u);
  EXPECT_LT(after["history"][2]["max"].get<double>(), 1e-3 * after["history"][0]["max"].get<double>());
  const Json trial = body_json(d().get("/api/v1/trials/" + std::to_string(after["history"][1]["trial_id"].get<int>())));
  EXPECT_EQ(trial["applied"]["ilc_session_id"], s["id"]);
  EXPECT_EQ(trial["applied"]["iteration"], 1);
  const Json ff = body_json(d().get(path + "/feedforward"));
  EXPECT_EQ(ff["iteration"], 3);
  EXPECT_EQ(ff["u_ff"].size(), body_json(d().get("/api/v1/references/" + std::to_string(t1_)))["length"].get<std::size_t>());
  for (const char* plot : {"convergence", "errors", "feedforward"}) {
    EXPECT_EQ(d().get(path + "/plots/" + plot + ".png")->status, 200) << plot;
  }
  const auto page = d().get("/reports/ilc-sessions/" + std::to_string(s["id"].get<int>()));
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("Convergence"), std::string::npos);
  EXPECT_NE(page->body.find("none (Q = 1)"), std::string::npos);
  EXPECT_NE(page->body.find("max |feedforward| (N)"), std::string::npos);  // dai's input is a force
  // A Gaussian Q in words, with its bandwidth and support.
  const Json g = body_json(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"q", {{"type", "gaussian"}, {"bandwidth_hz", 250}, {"support", 40}}}}));
  const auto g_page = d().get("/reports/ilc-sessions/" + std::to_string(g["id"].get<int>()));
  EXPECT_NE(html_unescape(g_page->body).find("zero-phase Gaussian, 250 Hz, support ±40 samples"), std::string::npos);
}

TEST_F(IlcApi, LabSessionLearnsFromUploadedTrialsAndRejectsMisfits) {
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"stage", "lab"}}), 400, "u_limit"));
  const Json s = body_json(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"stage", "lab"}, {"u_limit", 2000.0}}));
  const std::string path = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
  // The "rig": the same virtual stage, driven here with the feedforward the session hands out.
  const AxisModel axis = dai_double_mass();
  VirtualStage rig(axis.simulator);
  const Reference ref = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, 2e-4).reference;
  auto run_on_rig = [&]() {
    const Json ff = body_json(d().get(path + "/feedforward"));
    Eigen::VectorXd u(static_cast<Eigen::Index>(ff["u_ff"].size()));
    for (Eigen::Index k = 0; k < u.size(); ++k) u(k) = ff["u_ff"][static_cast<std::size_t>(k)];
    const TrialSignals t = rig.run({ref.position, Signal(u, 2e-4), std::nullopt});
    Json e = Json::array(), ufb = Json::array();
    for (Eigen::Index k = 0; k < t.e.length(); ++k) {
      e.push_back(t.e.samples()(k, 0));
      ufb.push_back(t.u_fb.samples()(k, 0));
    }
    return Json{{"signals", {{"e", e}, {"u_fb", ufb}}}, {"feedforward_id", ff["feedforward_id"]}};
  };
  const Json first = run_on_rig();
  const auto r1 = d().post_json(path + "/trials", first);
  ASSERT_EQ(r1->status, 200) << r1->body;
  EXPECT_EQ(body_json(r1)["iteration"], 1);
  // Misfits change nothing.
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", {{"signals", {{"e", {1.0, 2.0}}, {"u_fb", {1.0, 2.0}}}}}), 400, "signals.e"));
  Json no_ufb = first;
  no_ufb["signals"].erase("u_fb");
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", no_ufb), 400, "signals.u_fb"));
  EXPECT_EQ(body_json(d().get(path))["iteration"], 1);
  const auto r2 = d().post_json(path + "/trials", run_on_rig());
  ASSERT_EQ(r2->status, 200) << r2->body;
  const Json after = body_json(r2);
  EXPECT_LT(after["history"][1]["max"].get<double>(), 0.01 * after["history"][0]["max"].get<double>());
  // Stopped sessions take no more trials; sim sessions take none.
  ASSERT_EQ(d().post_json(path + "/stop", Json::object())->status, 200);
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", run_on_rig()), 409));
  const Json sim = body_json(d().post_json(sessions(dai_), {{"reference_id", t1_}}));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/ilc-sessions/" + std::to_string(sim["id"].get<int>()) + "/trials", first), 400, "stage"));
}

// The issued feedforward is part of the contract (issue 21): a trial run without it (the rig
// applied nothing where 15.5 N was issued) was accepted and the session declared itself
// converged at 942 nm, the error unchanged.
TEST_F(IlcApi, ALabUploadMustSayWhatItAppliedAndAMismatchIsRefused) {
  const Json s = body_json(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"stage", "lab"}, {"u_limit", 2000.0}}));
  const std::string path = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
  const AxisModel axis = dai_double_mass();
  VirtualStage rig(axis.simulator);
  const Reference ref = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, 2e-4).reference;
  const auto trial_with = [&](const Eigen::VectorXd& applied) {
    const TrialSignals t = rig.run({ref.position, Signal(applied, 2e-4), std::nullopt});
    Json e = Json::array(), ufb = Json::array(), uff = Json::array();
    for (Eigen::Index k = 0; k < t.e.length(); ++k) {
      e.push_back(t.e.samples()(k, 0));
      ufb.push_back(t.u_fb.samples()(k, 0));
      uff.push_back(applied(k));
    }
    return Json{{"signals", {{"e", e}, {"u_fb", ufb}, {"u_ff", uff}}}};
  };
  const auto issued = [&] {
    const Json ff = body_json(d().get(path + "/feedforward"));
    Eigen::VectorXd u(static_cast<Eigen::Index>(ff["u_ff"].size()));
    for (Eigen::Index k = 0; k < u.size(); ++k) u(k) = ff["u_ff"][static_cast<std::size_t>(k)];
    return std::make_pair(u, ff);
  };
  // Iteration 0 issues zeros; the rig applies them: learned.
  auto [u0, ff0] = issued();
  EXPECT_EQ(ff0["feedforward_id"], "ilc-" + std::to_string(s["id"].get<int>()) + "-0");
  EXPECT_EQ(ff0["digest"].get<std::string>().size(), 64u);
  ASSERT_EQ(d().post_json(path + "/trials", trial_with(u0))->status, 200);
  // Iteration 1 issues a real feedforward; the rig applies nothing.
  auto [u1, ff1] = issued();
  ASSERT_GT(u1.cwiseAbs().maxCoeff(), 1.0);
  const std::string before = d().get(path)->body;
  Json nothing = trial_with(Eigen::VectorXd::Zero(u1.size()));
  const auto refused = d().post_json(path + "/trials", nothing);
  EXPECT_TRUE(is_problem(refused, 409, "signals.u_ff")) << refused->body;
  // Neither u_ff nor feedforward_id: it does not say what ran.
  Json silent = nothing;
  silent["signals"].erase("u_ff");
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", silent), 400, "u_ff"));
  Json stale = silent;
  stale["feedforward_id"] = ff0["feedforward_id"];
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", stale), 409, "feedforward_id"));
  EXPECT_EQ(d().get(path)->body, before);  // nothing stored
  // Within the tolerance (a float32 log of the issued signal) it is the issued one.
  Eigen::VectorXd logged = u1.cast<float>().cast<double>();
  ASSERT_EQ(d().post_json(path + "/trials", trial_with(logged))->status, 200);
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", Json{{"signals", {{"e", {0.0}}}}, {"feedforward", 1}}), 400, "feedforward"));
  // Accepted on request: stored with a warning, never the trial that declares convergence.
  auto [u2, ff2] = issued();
  Json accepted = trial_with(0.5 * u2);
  accepted["accept_mismatch"] = true;
  const auto stored = d().post_json(path + "/trials", accepted);
  ASSERT_EQ(stored->status, 200) << stored->body;
  EXPECT_NE(body_json(stored)["warning"].get<std::string>().find("differs from the one issued"), std::string::npos);
  EXPECT_NE(body_json(stored)["status"], "converged");
  const Json trial = body_json(d().get("/api/v1/trials/" + std::to_string(body_json(stored)["trial_id"].get<int>())));
  EXPECT_EQ(trial["applied"]["feedforward_id"], ff2["feedforward_id"]);
  EXPECT_GT(trial["applied"]["u_ff_mismatch"].get<double>(), 0.1);
  // A session that would call the next trial converged (any change under 1000 %) does not, when
  // that trial's applied feedforward was not the one issued.
  const Json loose = body_json(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"stage", "lab"}, {"u_limit", 2000.0}, {"convergence_tolerance", 10.0}}));
  const std::string loose_path = "/api/v1/ilc-sessions/" + std::to_string(loose["id"].get<int>());
  const Json zero_ff = body_json(d().get(loose_path + "/feedforward"));
  ASSERT_EQ(d().post_json(loose_path + "/trials", trial_with(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(zero_ff["u_ff"].size()))))->status, 200);
  const Json next = body_json(d().get(loose_path + "/feedforward"));
  Eigen::VectorXd u_next(static_cast<Eigen::Index>(next["u_ff"].size()));
  for (Eigen::Index k = 0; k < u_next.size(); ++k) u_next(k) = next["u_ff"][static_cast<std::size_t>(k)];
  Json off = trial_with(1.02 * u_next);
  off["accept_mismatch"] = true;
  const Json after_off = body_json(d().post_json(loose_path + "/trials", off));
  EXPECT_EQ(after_off["status"], "waiting_for_trial") << after_off.dump().substr(0, 300);
  EXPECT_NE(after_off["status_reason"].get<std::string>().find("accept_mismatch"), std::string::npos) << after_off["status_reason"];
  // The same trial, applied as issued, converges it.
  ASSERT_EQ(body_json(d().post_json(loose_path + "/trials", [&] {
              const Json f = body_json(d().get(loose_path + "/feedforward"));
              Eigen::VectorXd u(static_cast<Eigen::Index>(f["u_ff"].size()));
              for (Eigen::Index k = 0; k < u.size(); ++k) u(k) = f["u_ff"][static_cast<std::size_t>(k)];
              return trial_with(u);
            }()))["status"],
            "converged");
}

TEST_F(IlcApi, BadSessionParametersNameTheField) {
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", 99999}}), 422, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"gamma", 2.0}}), 400, "gamma"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"q", {{"type", "gaussian"}, {"bandwidth_hz", 3000.0}}}}), 400, "q.bandwidth_hz"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"q", {{"type", "gaussian"}, {"bandwidth_hz", 50.0}, {"support", 5000}}}}), 400, "q.support"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"q", {{"type", "gaussian_ltv"}, {"beta_hz", 100.0},
                                                              {"segments", {{{"time_s", 0.05}, {"bandwidth_hz", -5.0}, {"width_samples", 7}}}}}}}), 400, "q.segments[0].bandwidth_hz"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(dai_), {{"reference_id", t1_}, {"algorithm", "magic"}}), 400, "algorithm"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(pkm_), {{"reference_id", star_}, {"algorithm", "tc_inversion"}}), 422, "algorithm"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(pkm_), {{"reference_id", t1_}}), 400, "reference_id"));  // 5 kHz reference on a 4 kHz axis
  EXPECT_TRUE(is_problem(d().get("/api/v1/ilc-sessions/987654"), 404));
}

TEST_F(IlcApi, SessionSurvivesARestartAndResumes) {
  char tmpl[] = "/tmp/fftune-ilc-restart-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::string path;
  Json before;
  {
    Daemon a("", dir);
    const int axis = body_json(a.post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    const int ref = body_json(a.post_json("/api/v1/references", kTrajectoryOne))["id"];
    const Json s = body_json(a.post_json("/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions", {{"reference_id", ref}}));
    path = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
    body_json(a.get("/api/v1/jobs/" + std::to_string(body_json(a.post_json(path + "/run", {{"iterations", 2}}))["job_id"].get<int>()) + "?wait=60"));
    before = body_json(a.get(path + "/feedforward"));
    a.stop();
  }
  Daemon b("", dir);
  const Json after = body_json(b.get(path + "/feedforward"));
  EXPECT_EQ(after["iteration"], 2);
  EXPECT_EQ(after["u_ff"], before["u_ff"]);
  const Json job = body_json(b.get("/api/v1/jobs/" + std::to_string(body_json(b.post_json(path + "/run", {{"iterations", 1}}))["job_id"].get<int>()) + "?wait=60"));
  EXPECT_EQ(job["status"], "succeeded");
  EXPECT_EQ(body_json(b.get(path))["iteration"], 3);
  b.stop();
  std::system(("rm -rf '" + dir + "'").c_str());
}

// Issue 18 item 4: a session on a reference without the rest the loop needs says so when it is
// created (the pipeline pads by itself; a session learns on the reference as given). Seed 000's
// trajectory one with its 10 ms lead-in and 50 ms dwell needs nothing; without them the
// warning names both and how many samples to add.
TEST_F(IlcApi, ASessionOnAReferenceWithoutRestWarns) {
  const int dai = body_json(d().post_json("/api/v1/axes", {{"name", "dai rest"}, {"preset", "dai-double-mass"}}))["id"];
  auto reference = [&](double lead_in, double dwell) {
    return body_json(d().post_json("/api/v1/references", {{"name", "t"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                                                          {"velocity", 0.6}, {"acceleration", 30}, {"jerk", 2000}, {"snap", 6e6},
                                                          {"lead_in", lead_in}, {"dwell", dwell}}))["id"].get<int>();
  };
  const auto rested = d().post_json(sessions(dai), {{"reference_id", reference(0.01, 0.05)}});
  ASSERT_EQ(rested->status, 201) << rested->body;
  EXPECT_FALSE(body_json(rested).contains("warnings")) << rested->body;
  const auto moving = d().post_json(sessions(dai), {{"reference_id", reference(0.0, 0.0)}});
  ASSERT_EQ(moving->status, 201) << moving->body;
  const Json w = body_json(moving);
  ASSERT_TRUE(w.contains("warnings")) << moving->body;
  const std::string text = w["warnings"][0];
  EXPECT_NE(text.find("0 samples at rest before the move"), std::string::npos) << text;
  EXPECT_NE(text.find("pre-actuation"), std::string::npos) << text;
  EXPECT_NE(text.find("end transient"), std::string::npos) << text;
}

TEST_F(IlcApi, Seed002JobsOnBristowPkm) {
  // Bandwidth search around the answer (fast), then the LTV tuning from Ω*_LTI.
  const auto search = d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"},
                                                      {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"start_hz", 250.0}, {"step_hz", 50.0}, {"max_hz", 400.0}}}});
  ASSERT_EQ(search->status, 202) << search->body;
  const Json s = wait_job(body_json(search)["id"]);
  EXPECT_EQ(s["result"]["max_convergent_hz"], 300.0);
  EXPECT_FALSE(s["result"]["steps"].back()["converged"].get<bool>());
  EXPECT_EQ(d().get("/api/v1/jobs/" + std::to_string(s["id"].get<int>()) + "/plots/bandwidth_search.png")->status, 200);
  EXPECT_EQ(s["result"]["excitation"], "reference");
  // Seed 002 sec. IV-B-2 as described: a step, iterated to convergence (core test
  // Seed002BandwidthSearch): 300 Hz then grows, as eq. 5 (1.30) predicts.
  const auto stepped = d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"},
                                                       {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"start_hz", 250.0}, {"step_hz", 50.0},
                                                                   {"max_hz", 400.0}, {"excitation", "step"}, {"iterations", 40}, {"convergence_tolerance", 0.01}}}});
  ASSERT_EQ(stepped->status, 202) << stepped->body;
  const Json st = wait_job(body_json(stepped)["id"]);
  EXPECT_EQ(st["result"]["max_convergent_hz"], 250.0);
  EXPECT_EQ(st["result"]["excitation"], "step");
  for (auto& step : st["result"]["steps"]) EXPECT_EQ(step["converged"].get<bool>(), step["eq5_max_product"].get<double>() < 1.0) << step.dump().substr(0, 200);
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"}, {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"excitation", "chirp"}}}}),
                         400, "params.excitation"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"}, {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"convergence_tolerance", 1.5}}}}),
                         400, "params.convergence_tolerance"));
  const auto ltv = d().post_json("/api/v1/jobs", {{"kind", "ltv_q_tuning"},
                                                   {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"lti_bandwidth_hz", 300.0}}}});
  ASSERT_EQ(ltv->status, 202) << ltv->body;
  const Json t = wait_job(body_json(ltv)["id"]);
  const Json& r = t["result"];
  EXPECT_EQ(r["profile"]["type"], "gaussian_ltv");
  EXPECT_FALSE(r["alpha_segments"].empty());
  ASSERT_EQ(r["feedback_max"].size(), 3u);
  for (int axis : {0, 1}) {
    EXPECT_LT(r["lti_max"][axis].get<double>(), 0.15 * r["feedback_max"][axis].get<double>());
    EXPECT_LT(r["ltv_max"][axis].get<double>(), 0.6 * r["lti_max"][axis].get<double>());
  }
  const std::string base = "/api/v1/jobs/" + std::to_string(t["id"].get<int>());
  for (const char* plot : {"errors", "profile", "wvtf", "contour"}) EXPECT_EQ(d().get(base + "/plots/" + plot + ".png")->status, 200) << plot;
  EXPECT_EQ(d().get(base + "/signals/profile_hz")->status, 200);
  const auto page = d().get("/reports/jobs/" + std::to_string(t["id"].get<int>()));
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("Table II"), std::string::npos);
  // The profile the job found is a valid session Q.
  Json q = r["profile"];
  const auto session = d().post_json(sessions(pkm_), {{"reference_id", star_}, {"q", q}});
  EXPECT_EQ(session->status, 201) << session->body;
}

TEST_F(IlcApi, JobSubmissionErrorsAndCancellation) {
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "nope"}, {"params", Json::object()}}), 400, "kind"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"}, {"params", {{"reference_id", star_}}}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"}, {"params", {{"axis_id", 987654}, {"reference_id", star_}}}}), 422, "params.axis_id"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/jobs", {{"kind", "wvtf"}, {"params", {{"trial_id", 987654}, {"lti_bandwidth_hz", 300.0}}}}), 422, "params.trial_id"));
  const Json kinds = body_json(d().get("/api/v1/jobs/kinds"));
  EXPECT_GE(kinds["total"].get<int>(), 5);
  // A long search, cancelled while it runs (or while queued).
  const Json job = body_json(d().post_json("/api/v1/jobs", {{"kind", "q_bandwidth_search"},
                                                             {"params", {{"axis_id", pkm_}, {"reference_id", star_}, {"start_hz", 10.0}, {"step_hz", 1.0}, {"iterations", 50}}}}));
  const std::string path = "/api/v1/jobs/" + std::to_string(job["id"].get<int>());
  ASSERT_EQ(d().post_json(path + "/cancel", Json::object())->status, 200);
  const Json done = body_json(d().get(path + "?wait=60"));
  EXPECT_EQ(done["status"], "cancelled");
  EXPECT_TRUE(is_problem(d().post_json(path + "/cancel", Json::object()), 409));
  EXPECT_TRUE(is_problem(d().get("/api/v1/jobs/987654"), 404));
  EXPECT_TRUE(is_problem(d().get(path + "?wait=-1"), 400, "wait"));
}

}  // namespace
}  // namespace fftune::testing
