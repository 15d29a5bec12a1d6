// Crash safety of trial uploads (issue 9, first part): fftuned is killed with SIGKILL at a random
// moment while a client uploads trials, then restarted on the same database, several times. After
// each restart SQLite's integrity check passes, every upload that was answered 201 is there with
// its samples bit-exact, and every stored trial is whole (an upload cut off before its answer may
// or may not be there, but never half).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <random>
#include <thread>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

std::string integrity(const std::string& db) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return "cannot open";
  std::string result;
  sqlite3_exec(h, "PRAGMA integrity_check", [](void* out, int, char** v, char**) {
    *static_cast<std::string*>(out) += v[0] ? v[0] : "";
    return 0;
  }, &result, nullptr);
  sqlite3_close(h);
  return result;
}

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
    EXPECT_EQ(integrity(d.database_path()), "ok") << "round " << round;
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

}  // namespace
}  // namespace fftune::testing
