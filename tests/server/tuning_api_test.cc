// API tests of tuning sessions (iterative feedforward tuning task by task) against a real
// fftuned: the lab-stage protocol with a rig simulated in the test, the virtual-stage run job,
// the u_limit guard, restart persistence, and bad input.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/triangle.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

Json triangle(const std::string& name, double amplitude, double delay, double dwell) {
  return {{"name", name}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", amplitude},
          {"periods", 2},  {"delay", delay},      {"dwell", dwell}};
}

std::vector<double> as_vector(const Json& j) { return j.get<std::vector<double>>(); }

Json upload(const TrialSignals& t, int reference_id) {
  auto col = [](const Signal& s) { return std::vector<double>(s.samples().data(), s.samples().data() + s.length()); };
  return {{"reference_id", reference_id}, {"signals", {{"e", col(t.e)}, {"y", col(t.y)}, {"u_ff", col(t.u_ff)}, {"u_fb", col(t.u_fb)}}}};
}

class TuningApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / ("fftune-tuning-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    daemon_ = new Daemon("--workers 1", dir_.string());
    piezo_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "piezo"}, {"preset", "feng-piezo"}}))["id"];
    pkm_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "pkm"}, {"preset", "bristow-pkm"}}))["id"];
    r1_ = body_json(daemon_->post_json("/api/v1/references", triangle("r1", 1.5e-6, 0.01, 0.03)))["id"];
    r2_ = body_json(daemon_->post_json("/api/v1/references", triangle("r2", 2e-6, 0.01, 0.03)))["id"];
    other_rate_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "1 kHz"}, {"sample_time", 1e-3}, {"kind", "triangle"},
                                                                      {"period", 0.1}, {"amplitude", 1e-6}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
    std::filesystem::remove_all(dir_);
  }
  static Daemon* daemon_;
  static std::filesystem::path dir_;
  static int piezo_, pkm_, r1_, r2_, other_rate_;
  const Daemon& d() const { return *daemon_; }
  static std::string sessions(int axis) { return "/api/v1/axes/" + std::to_string(axis) + "/tuning-sessions"; }
  static Reference reference(int which) {
    const double T = 1e-4;
    return which == 1 ? triangle_reference({0.1, 1.5e-6, 2, 0.01, 0.03}, T) : triangle_reference({0.1, 2e-6, 2, 0.01, 0.03}, T);
  }
};
Daemon* TuningApi::daemon_ = nullptr;
std::filesystem::path TuningApi::dir_;
int TuningApi::piezo_ = 0, TuningApi::pkm_ = 0, TuningApi::r1_ = 0, TuningApi::r2_ = 0, TuningApi::other_rate_ = 0;

// The lab protocol: fetch the feedforward for the reference about to run, run it on the rig
// (here a virtual stage in the test process, unknown to the daemon), upload the trial.
TEST_F(TuningApi, LabStageBasisTuningTaskByTaskOnVaryingReferences) {
  const auto created = d().post_json(sessions(piezo_), {{"method", "basis"}, {"stage", "lab"}, {"estimator", "least_squares"}, {"u_limit", 10.0}});
  ASSERT_EQ(created->status, 201) << created->body;
  const Json s = body_json(created);
  EXPECT_EQ(s["parameters"]["terms"], Json({"position", "velocity", "acceleration", "jerk"}));
  const std::string path = "/api/v1/tuning-sessions/" + std::to_string(s["id"].get<int>());
  VirtualStage rig(feng_piezo().simulator);
  std::vector<double> rms;
  for (int task = 0; task < 6; ++task) {
    const int which = task < 3 ? 1 : 2;
    const int ref_id = which == 1 ? r1_ : r2_;
    const Reference ref = reference(which);
    const Json ff = body_json(d().get(path + "/feedforward?reference_id=" + std::to_string(ref_id)));
    ASSERT_EQ(ff["length"], ref.length());
    // Independent check: u_ff = Σ θ_i ψ_i(z^-1) r with ψ_i the backward differences.
    const Json now = body_json(d().get(path));
    const std::vector<double> theta = as_vector(now["theta"]), u = as_vector(ff["u_ff"]);
    const Eigen::VectorXd p = ref.position.channel(0);
    Eigen::VectorXd d1 = p, expected = theta[0] * p;
    for (int order = 1; order <= 3; ++order) {
      Eigen::VectorXd next(p.size());
      for (Eigen::Index k = 0; k < p.size(); ++k) next(k) = (d1(k) - (k > 0 ? d1(k - 1) : 0.0)) / 1e-4;
      d1 = next;
      expected += theta[static_cast<std::size_t>(order)] * d1;
    }
    for (Eigen::Index k = 0; k < p.size(); k += 97) EXPECT_NEAR(u[static_cast<std::size_t>(k)], expected(k), 1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()));
    const TrialSignals t = rig.run({ref.position, Signal(Eigen::Map<const Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size())), 1e-4),
                                    std::nullopt});
    Json body = upload(t, ref_id);
    body["feedforward_id"] = ff["feedforward_id"];
    EXPECT_EQ(ff["feedforward_id"], "tuning-" + std::to_string(s["id"].get<int>()) + "-" + std::to_string(task) + "-" + std::to_string(ref_id));
    const auto posted = d().post_json(path + "/trials", body);
    ASSERT_EQ(posted->status, 200) << posted->body;
    const Json after = body_json(posted);
    EXPECT_EQ(after["iteration"], task + 1);
    rms.push_back(after["history"].back()["rms"]);
    const Json trial = body_json(d().get("/api/v1/trials/" + std::to_string(after["trial_id"].get<int>())));
    EXPECT_EQ(trial["reference_id"], ref_id);
    EXPECT_EQ(trial["applied"]["tuning_session_id"], s["id"]);
  }
  // Feedback only (237 nm) → the tuned polynomial basis (~24 nm), also after the reference changed.
  EXPECT_LT(rms[2], 0.3 * rms[0]);
  EXPECT_LT(rms[5], 0.3 * rms[0]);
  // The current θ as a candidate controller.
  const auto c = d().post_json(path + "/controller", Json::object());
  ASSERT_EQ(c->status, 201) << c->body;
  const Json controller = body_json(c);
  EXPECT_EQ(controller["kind"], "iv_basis");
  EXPECT_EQ(controller["provenance"]["tuning_session_id"], s["id"]);
  EXPECT_EQ(controller["provenance"]["iteration"], 6);
  EXPECT_EQ(controller["definition"]["basis"]["coefficients"], body_json(d().get(path))["theta"]);
  // The θ a named task ran with (it was ignored before: the current θ was stored).
  const Json history = body_json(d().get(path))["history"];
  const auto third = d().post_json(path + "/controller", {{"iteration", 3}, {"name", "task 3"}});
  ASSERT_EQ(third->status, 201) << third->body;
  EXPECT_EQ(body_json(third)["provenance"]["iteration"], 3);
  EXPECT_EQ(body_json(third)["definition"]["basis"]["coefficients"], history[3]["theta"]);
  EXPECT_NE(history[3]["theta"], body_json(d().get(path))["theta"]);
  EXPECT_TRUE(is_problem(d().post_json(path + "/controller", {{"iteration", 7}}), 400, "iteration"));
  EXPECT_TRUE(is_problem(d().post_json(path + "/controller", {{"iterations", 3}}), 400, "iterations"));
  // A sim-stage run is refused on a lab session, and vice versa below.
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", {{"signals", {{"e", {0.0}}}}}), 400, "reference_id"));
  EXPECT_TRUE(is_problem(d().get(path + "/feedforward?reference_id=" + std::to_string(other_rate_)), 400, "reference_id"));
}

// MDI on the virtual stage as a job, then the daemon restarts and the session continues where it was.
TEST_F(TuningApi, SimRunJobAndRestartKeepTheState) {
  const Json s = body_json(d().post_json(sessions(piezo_), {{"method", "mdi"}, {"estimator", "least_squares"}}));
  const std::string path = "/api/v1/tuning-sessions/" + std::to_string(s["id"].get<int>());
  const auto run = d().post_json(path + "/run", {{"schedule", {{{"reference_id", r1_}, {"iterations", 2}}, {{"reference_id", r2_}, {"iterations", 2}}}}});
  ASSERT_EQ(run->status, 202) << run->body;
  const Json job = body_json(d().get("/api/v1/jobs/" + std::to_string(body_json(run)["job_id"].get<int>()) + "?wait=60"));
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  const Json after = body_json(d().get(path));
  EXPECT_EQ(after["iteration"], 4);
  EXPECT_EQ(after["status"], "waiting_for_trial");
  ASSERT_EQ(after["history"].size(), 4u);
  EXPECT_EQ(after["history"][2]["reference_id"], r2_);
  EXPECT_LT(after["history"][3]["rms"].get<double>(), 0.1 * after["history"][0]["rms"].get<double>());
  const std::string ff_before = d().get(path + "/feedforward?reference_id=" + std::to_string(r2_))->body;
  ASSERT_EQ(daemon_->stop(), 0);
  delete daemon_;
  daemon_ = new Daemon("--workers 1", dir_.string());
  const Json restarted = body_json(d().get(path));
  EXPECT_EQ(restarted["iteration"], 4);
  EXPECT_EQ(restarted["theta"], after["theta"]);
  EXPECT_EQ(d().get(path + "/feedforward?reference_id=" + std::to_string(r2_))->body, ff_before);
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", {{"reference_id", r1_}, {"signals", {{"e", {0.0}}}}}), 400, "stage"));
}

// The stage never gets a feedforward above u_limit, and asking for it (a GET, which a read token
// may make) changes nothing: the session stays as it was until its owner stops it.
TEST_F(TuningApi, ULimitGuardRefusesTheFeedforwardAndTheGetChangesNothing) {
  const Json s = body_json(d().post_json(sessions(piezo_), {{"method", "basis"}, {"stage", "lab"}, {"estimator", "least_squares"}, {"u_limit", 1e-3}}));
  const std::string path = "/api/v1/tuning-sessions/" + std::to_string(s["id"].get<int>());
  VirtualStage rig(feng_piezo().simulator);
  const Reference ref = reference(1);
  const TrialSignals t = rig.run({ref.position, Signal::zeros(ref.length(), 1, 1e-4), std::nullopt});  // θ = 0: no feedforward
  const auto first = d().post_json(path + "/trials", upload(t, r1_));
  ASSERT_EQ(first->status, 200) << first->body;
  const Json before = body_json(d().get(path));
  const auto refused = d().get(path + "/feedforward?reference_id=" + std::to_string(r1_));
  EXPECT_TRUE(is_problem(refused, 409));
  EXPECT_NE(refused->body.find("u_limit"), std::string::npos) << refused->body;
  EXPECT_NE(refused->body.find("unchanged"), std::string::npos) << refused->body;
  const Json after = body_json(d().get(path));
  EXPECT_EQ(after, before);
  EXPECT_EQ(after["status"], "waiting_for_trial");
  const auto stopped = d().post_json(path + "/stop", Json::object());
  ASSERT_EQ(stopped->status, 200) << stopped->body;
  EXPECT_EQ(body_json(d().get(path))["status"], "stopped");
  EXPECT_TRUE(is_problem(d().post_json(path + "/trials", upload(t, r1_)), 409));
}

TEST_F(TuningApi, BadInputNamesTheFieldAndStoresNothing) {
  const auto before = body_json(d().get(sessions(piezo_)))["total"].get<int>();
  EXPECT_TRUE(is_problem(d().post_json(sessions(piezo_), {{"method", "basis"}, {"stage", "lab"}}), 400, "u_limit"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(piezo_), {{"method", "lqr"}}), 400, "method"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(piezo_), {{"method", "iv"}, {"terms", {"velocity", "velocity"}}}), 400, "terms"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(piezo_), {{"method", "mdi"}, {"taps", 0}}), 400, "taps"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(piezo_), {{"method", "mdi"}, {"gain", 1}}), 400, "gain"));
  EXPECT_TRUE(is_problem(d().post_json(sessions(pkm_), {{"method", "iv"}}), 400, "axis"));
  EXPECT_EQ(body_json(d().get(sessions(piezo_)))["total"].get<int>(), before);
  EXPECT_TRUE(is_problem(d().get("/api/v1/tuning-sessions/999999"), 404));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/tuning-sessions/999999/run", {{"reference_id", r1_}}), 404));
}

}  // namespace
}  // namespace fftune::testing
