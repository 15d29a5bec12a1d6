// Crash safety of trial uploads and of lab-stage ILC iterations (issue 9): fftuned is killed with
// SIGKILL at a random moment while a client uploads trials, then restarted on the same database,
// several times. After each restart SQLite's integrity check passes, every upload that was answered
// 2xx is there with its samples bit-exact, and every stored trial is whole (an upload cut off before
// its answer may or may not be there, but never half).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <random>
#include <thread>

#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

TEST(CrashSafety, KillNineDuringUploadsLosesNothingThatWasAnswered) {
  char tmpl[] = "/tmp/fftune-crash-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  constexpr int kRounds = 6;
  constexpr int kSamples = 20000;
  std::mt19937 rng(2026);
  std::map<int, std::vector<double>> answered;  // trial id → uploaded e
  int axis = 0, kills = 0;
  for (int round = 0; round < kRounds; ++round) {
    Daemon d("", dir);
    ASSERT_TRUE(d.running()) << d.log();
    EXPECT_EQ(sqlite_integrity_check(d.database_path()), "ok") << "round " << round;
    if (axis == 0) axis = body_json(d.post_json("/api/v1/axes", {{"name", "crash"}, {"preset", "dai-double-mass"}}))["id"];
    // Everything answered so far is there, bit for bit.
    for (const auto& [id, e] : answered) {
      const auto r = d.get("/api/v1/trials/" + std::to_string(id) + "/signals");
      ASSERT_TRUE(r && r->status == 200) << "trial " << id << " lost after round " << round;
      EXPECT_EQ(body_json(r)["e"].get<std::vector<double>>(), e) << "trial " << id;
    }
    // Every stored trial is whole.
    const Json list = body_json(d.get("/api/v1/axes/" + std::to_string(axis) + "/trials?limit=1000"));
    for (const Json& t : list["items"]) EXPECT_EQ(t["length"], kSamples) << t.dump();
    EXPECT_GE(list["total"].get<std::size_t>(), answered.size());
    if (round + 1 == kRounds) break;
    // Upload until killed.
    std::atomic<bool> stop{false};
    std::map<int, std::vector<double>> fresh;
    std::atomic<int> stored{0};
    std::thread client([&, seed = rng()] {
      std::mt19937 g(seed);
      std::normal_distribution<double> n(0.0, 1e-6);
      while (!stop) {
        std::vector<double> e(kSamples);
        for (double& v : e) v = n(g);
        const auto r = d.post_json("/api/v1/axes/" + std::to_string(axis) + "/trials", {{"signals", {{"e", e}, {"y", e}, {"u_fb", e}}}});
        if (!r) break;  // the daemon is gone
        if (r->status == 201) {
          fresh[body_json(r)["id"].get<int>()] = std::move(e);
          ++stored;
        } else {
          ADD_FAILURE() << r->status << " " << r->body.substr(0, 300);
        }
      }
    });
    // At least two answered uploads per round however loaded the machine is, then a random moment.
    for (int i = 0; i < 3000 && stored.load() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 450)(rng)));
    d.kill_hard();
    stop = true;
    client.join();
    kills += 1;
    answered.insert(fresh.begin(), fresh.end());
  }
  EXPECT_GE(answered.size(), 2u * (kRounds - 1)) << "the uploads must have run";
  std::printf("%d kills, %zu answered uploads all intact\n", kills, answered.size());
  std::system(("rm -rf '" + dir + "'").c_str());
}

// Lab-stage ILC: the rig fetches the feedforward of iteration j, runs, uploads the trial; the
// daemon learns and answers iteration j + 1. Killed with SIGKILL at random moments during that
// loop and restarted: the session is at the iteration of the last answered upload (or one past
// it, if the upload in flight was committed but its answer lost — never half of one), each
// iteration has its trial, every answered upload's error is there bit-exact, the feedforward of
// the current iteration is served, and learning goes on from there.
TEST(CrashSafety, KillNineDuringLabIlcUploadsResumesAtTheStoredIteration) {
  char tmpl[] = "/tmp/fftune-crash-ilc-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  constexpr int kRounds = 5;
  std::mt19937 rng(2027);
  const AxisModel model = dai_double_mass();
  VirtualStage rig(model.simulator);
  const Reference ref = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.01, 0.05}, 2e-4).reference;
  std::string session;
  std::map<int, std::vector<double>> answered;  // iteration learned from → e uploaded for it
  int last_answered = 0, committed_unanswered = 0;
  for (int round = 0; round < kRounds; ++round) {
    Daemon d("", dir);
    ASSERT_TRUE(d.running()) << d.log();
    EXPECT_EQ(sqlite_integrity_check(d.database_path()), "ok") << "round " << round;
    if (session.empty()) {
      const int axis = body_json(d.post_json("/api/v1/axes", {{"name", "lab"}, {"preset", "dai-double-mass"}}))["id"];
      const int reference = body_json(d.post_json("/api/v1/references", {{"name", "traj one"}, {"sample_time", 2e-4}, {"kind", "fourth_order"},
                                                                          {"distance", 0.06}, {"velocity", 0.6}, {"acceleration", 30.0}, {"jerk", 2000.0},
                                                                          {"snap", 6e6}, {"lead_in", 0.01}, {"dwell", 0.05}}))["id"];
      const Json s = body_json(d.post_json("/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions",
                                           {{"reference_id", reference}, {"stage", "lab"}, {"u_limit", 2000.0}, {"max_iterations", 1000},
                                            {"convergence_tolerance", 0.0}}));
      session = "/api/v1/ilc-sessions/" + std::to_string(s["id"].get<int>());
    }
    // What is stored after the kill: whole iterations only, none answered is lost.
    const Json stored = body_json(d.get(session));
    const int iteration = stored["iteration"];
    EXPECT_GE(iteration, last_answered) << "round " << round << ": an answered upload was lost";
    EXPECT_LE(iteration, last_answered + 1) << "round " << round;
    ASSERT_EQ(stored["history"].size(), static_cast<std::size_t>(iteration)) << stored.dump().substr(0, 300);
    for (const Json& h : stored["history"]) {
      const int j = h["iteration"];
      const auto t = d.get("/api/v1/trials/" + std::to_string(h["trial_id"].get<int>()) + "/signals");
      ASSERT_TRUE(t && t->status == 200) << "iteration " << j << "'s trial is missing";
      if (answered.count(j)) {
        EXPECT_EQ(body_json(t)["e"].get<std::vector<double>>(), answered[j]) << "iteration " << j;
      }
    }
    committed_unanswered += iteration - last_answered;
    last_answered = iteration;
    if (round + 1 == kRounds) break;
    // The rig loop until killed.
    std::atomic<bool> stop{false};
    std::atomic<int> uploads{0};
    std::map<int, std::vector<double>> fresh;
    int fresh_last = last_answered;
    std::thread client([&] {
      while (!stop) {
        const auto ff = d.get(session + "/feedforward");
        if (!ff) break;
        ASSERT_EQ(ff->status, 200) << ff->body;
        const Json f = body_json(ff);
        const int j = f["iteration"];
        Eigen::VectorXd u(static_cast<Eigen::Index>(f["u_ff"].size()));
        for (Eigen::Index k = 0; k < u.size(); ++k) u(k) = f["u_ff"][static_cast<std::size_t>(k)];
        const TrialSignals run = rig.run({ref.position, Signal(u, 2e-4), std::nullopt});
        std::vector<double> e(run.e.samples().col(0).data(), run.e.samples().col(0).data() + run.e.length());
        std::vector<double> ufb(run.u_fb.samples().col(0).data(), run.u_fb.samples().col(0).data() + run.u_fb.length());
        const auto r = d.post_json(session + "/trials", {{"signals", {{"e", e}, {"u_fb", ufb}}}, {"feedforward_id", f["feedforward_id"]}});
        if (!r) break;  // killed
        ASSERT_EQ(r->status, 200) << r->body;
        EXPECT_EQ(body_json(r)["iteration"], j + 1);
        fresh[j] = std::move(e);
        fresh_last = j + 1;
        ++uploads;
      }
    });
    for (int i = 0; i < 3000 && uploads.load() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 300)(rng)));
    d.kill_hard();
    stop = true;
    client.join();
    answered.insert(fresh.begin(), fresh.end());
    last_answered = fresh_last;
  }
  EXPECT_GE(last_answered, 2 * (kRounds - 1)) << "the rig loop must have run";
  std::printf("%d kills during lab-stage ILC uploads; %d iterations, every answered one intact; %d committed whose answer was cut off\n",
              kRounds - 1, last_answered, committed_unanswered);
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
}  // namespace fftune::testing
