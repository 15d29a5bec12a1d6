#pragma once
// The fixture of the feedforward job kinds' API tests (tests/server/kinds/<kind>_test.cc and
// tests/server/ff_api_test.cc): one fftuned on loopback with the presets and references they use,
// and seed 000's pipeline run once per process (every test of the suite FfApiTest runs in one
// process: cmake/gtest_suites.cmake). Truths used: seed 000 sec. V-A's numbers (checked against an
// independent numpy fit), closed-form targets built from the reference's own derivatives, and a
// ΔF filter run by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {

inline const Json kTrajectoryOne = {{"name", "traj one"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.6},     {"acceleration", 30.0}, {"jerk", 2000.0},      {"snap", 6e6},
                             {"lead_in", 0.01},     {"dwell", 0.05}};
inline const Json kTrajectoryTwo = {{"name", "traj two"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.7},     {"acceleration", 25.0}, {"jerk", 2500.0},      {"snap", 6e6},
                             {"lead_in", 0.01},     {"dwell", 0.05}};
// Seed 003's triangles on the 10 kHz piezo: two of the same length (NOILC carries its signal from
// one to the next) but other period and amplitude.
inline const Json kTriangleOne = {{"name", "triangle one"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1},
                           {"amplitude", 2e-6},      {"periods", 2},        {"delay", 0.01},      {"dwell", 0.03}};
inline const Json kTriangleTwo = {{"name", "triangle two"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.05},
                           {"amplitude", 3e-6},      {"periods", 4},        {"delay", 0.01},      {"dwell", 0.03}};

// seed 000 sec. V-A: 25 kg, 0.01, 2.16e-6; an independent numpy least squares on the same ILC
// signal gives these (the daemon's own values agree to 1e-4).
inline constexpr double kNumpyAcceleration = 24.9997, kNumpyJerk = 0.009934, kNumpySnap = 2.127e-6;

inline std::vector<double> doubles(const Json& a) { return a.get<std::vector<double>>(); }

inline double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

inline double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

class FfApiTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--workers 2");
    auto create = [](const std::string& path, const Json& body) -> int {
      const auto r = daemon_->post_json(path, body);
      EXPECT_TRUE(r && r->status == 201) << path << " " << body.dump() << ": " << (r ? r->body : "no response");
      return body_json(r).value("id", 0);
    };
    dai_ = create("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}});
    feng_ = create("/api/v1/axes", {{"name", "feng"}, {"preset", "feng-piezo"}});
    pkm_ = create("/api/v1/axes", {{"name", "pkm"}, {"preset", "bristow-pkm"}});
    t1_ = create("/api/v1/references", kTrajectoryOne);
    t2_ = create("/api/v1/references", kTrajectoryTwo);
    tri1_ = create("/api/v1/references", kTriangleOne);
    tri2_ = create("/api/v1/references", kTriangleTwo);
    star_ = create("/api/v1/references", {{"name", "star"}, {"sample_time", 2.5e-4}, {"kind", "star"}});
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
    pipeline_ = Json();
  }

  static Daemon* daemon_;
  static int dai_, feng_, pkm_, t1_, t2_, tri1_, tri2_, star_;
  static Json pipeline_;
  const Daemon& d() const { return *daemon_; }

  static std::string id_path(const std::string& base, int id, const std::string& tail = "") {
    return "/api/v1/" + base + "/" + std::to_string(id) + tail;
  }
  Json get(const std::string& path) const {
    const auto r = d().get(path);
    EXPECT_TRUE(r && r->status == 200) << path << ": " << (r ? r->body : "no response");
    return body_json(r);
  }
  /// Submits a job and waits for its terminal state (Daemon::run_job).
  Json run_job(const std::string& kind, const Json& params) const { return d().run_job(kind, params); }
  /// As run_job, expecting success.
  Json succeeded(const std::string& kind, const Json& params) const { return d().succeeded_job(kind, params); }
  Json signals(int reference) const { return get(id_path("references", reference, "/signals")); }
  int job_total() const { return get("/api/v1/jobs")["total"]; }
  int controller_total(int axis) const { return get(id_path("axes", axis, "/controllers"))["total"]; }
  int trial_total(int axis) const { return get(id_path("axes", axis, "/trials"))["total"]; }

  /// Seed 000's whole procedure on dai, run once per process (several tests read it). Results are
  /// read through non-const Json throughout: a missing key then reads as null (a test failure)
  /// instead of tripping nlohmann's assertion.
  Json& pipeline() const {
    // pole_margin 0: seed 000's search, whose ΔF gain the tests below reproduce (the default
    // margin of 1e-3 gives 5× instead of 19×: PipelineTest.TheDefaultPoleMargin…).
    if (pipeline_.is_null())
      pipeline_ = succeeded("pipeline", {{"axis_id", dai_}, {"reference_id", t1_}, {"evaluate_reference_ids", {t2_}}, {"pole_margin", 0.0}});
    return pipeline_;
  }
  int pipeline_controller(const std::string& name) const { return pipeline().at("result").at("controller_ids").at(name); }
};

}  // namespace fftune::testing
