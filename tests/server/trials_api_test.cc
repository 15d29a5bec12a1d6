// API tests of /references, /axes/{id}/trials, /axes/{id}/simulate and /trials against a real
// fftuned on loopback.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/metrics/metrics.h"
#include "core/presets/presets.h"
#include "core/stage/virtual_stage.h"
#include "core/trajectory/fourth_order.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

const Json kTrajectoryOne = {{"name", "trajectory one"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.6},           {"acceleration", 30.0}, {"jerk", 2000.0},      {"snap", 6e6},
                             {"dwell", 0.05}};

class TrialsApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon("--max-samples 200000");
    axis_id_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    ref_id_ = body_json(daemon_->post_json("/api/v1/references", kTrajectoryOne))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static int axis_id_, ref_id_;
  const Daemon& d() const { return *daemon_; }
  static std::string axis_path(const std::string& tail = "") { return "/api/v1/axes/" + std::to_string(axis_id_) + tail; }
  int trial_count() const { return body_json(d().get(axis_path("/trials")))["total"]; }
};
Daemon* TrialsApi::daemon_ = nullptr;
int TrialsApi::axis_id_ = 0;
int TrialsApi::ref_id_ = 0;

TEST_F(TrialsApi, ReferenceSignalsAreThePlannersSeed000TrajectoryOne) {
  const Json meta = body_json(d().get("/api/v1/references/" + std::to_string(ref_id_)));
  EXPECT_EQ(meta["kind"], "fourth_order");
  const Json s = body_json(d().get("/api/v1/references/" + std::to_string(ref_id_) + "/signals"));
  const FourthOrderProfile p = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.0, 0.05}, 2e-4);
  ASSERT_EQ(s["position"].size(), static_cast<std::size_t>(p.reference.length()));
  for (std::size_t k = 0; k < s["position"].size(); k += 97) {
    EXPECT_EQ(s["position"][k].get<double>(), p.reference.position.samples()(static_cast<Eigen::Index>(k), 0));
    EXPECT_EQ(s["snap"][k].get<double>(), p.reference.snap.samples()(static_cast<Eigen::Index>(k), 0));
  }
  const auto csv = d().get("/api/v1/references/" + std::to_string(ref_id_) + "/signals", {{"Accept", "text/csv"}});
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv");
  EXPECT_EQ(csv->body.substr(0, 40), "t,position,velocity,acceleration,jerk,sn");
}

TEST_F(TrialsApi, TriangleStarAndSampledReferences) {
  const Json tri = body_json(d().post_json(
      "/api/v1/references", {{"name", "r2"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", 2e-6}, {"periods", 2}}));
  EXPECT_EQ(tri["length"], 2001);
  const Json star = body_json(d().post_json("/api/v1/references", {{"name", "star"}, {"sample_time", 2.5e-4}, {"kind", "star"}}));
  EXPECT_EQ(star["channels"], 2);
  const auto sampled = d().post_json("/api/v1/references", {{"name", "s"}, {"sample_time", 1e-3}, {"kind", "samples"}, {"position", {{0.0, 1.0, 2.0}, {0.0, 0.0, 1.0}}}});
  ASSERT_EQ(sampled->status, 201) << sampled->body;
  const Json sig = body_json(d().get("/api/v1/references/" + std::to_string(body_json(sampled)["id"].get<int>()) + "/signals"));
  EXPECT_DOUBLE_EQ(sig["velocity"][0][0].get<double>(), 1000.0);  // forward difference
  EXPECT_DOUBLE_EQ(sig["velocity"][0][2].get<double>(), 0.0);     // at rest after the end
}

TEST_F(TrialsApi, BadReferencesNameTheField) {
  Json r = kTrajectoryOne;
  r["velocity"] = -1.0;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", r), 400, "velocity"));
  r = kTrajectoryOne;
  r["kind"] = "spiral";
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", r), 400, "kind"));
  r = kTrajectoryOne;
  r["dwell"] = 100.0;  // 500 000 samples > --max-samples 200000
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", r), 400, "distance"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", {{"name", "s"}, {"sample_time", 1e-3}, {"kind", "samples"}, {"position", {{0.0, 1.0}, {0.0}}}}), 400, "position[1]"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/references", {{"name", "s"}, {"sample_time", 0}, {"kind", "samples"}, {"position", {0.0, 1.0}}}), 400, "sample_time"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/references/424242/signals"), 404));
}

TEST_F(TrialsApi, SimulateStoresATrialWhoseMetricsMatchTheVirtualStage) {
  const auto r = d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}});
  ASSERT_EQ(r->status, 201) << r->body;
  const Json t = body_json(r);
  EXPECT_EQ(t["source"], "sim");
  // The same trial computed here directly (noise-free preset): identical metrics.
  const AxisModel axis = dai_double_mass();
  VirtualStage stage(axis.simulator);
  const Reference ref = plan_fourth_order({0.06, 0.6, 30.0, 2000.0, 6e6, 0.0, 0.05}, 2e-4).reference;
  const ErrorMetrics m = error_metrics(stage.run({ref.position, Signal::zeros(0, 1, 2e-4), std::nullopt}).e);
  EXPECT_DOUBLE_EQ(t["metrics"]["rms"].get<double>(), m.rms(0));
  EXPECT_DOUBLE_EQ(t["metrics"]["max"].get<double>(), m.max_abs(0));
  EXPECT_GT(m.max_abs(0), 10e-6);  // tens of µm without feedforward (seed 000 Fig. 6a)
  const Json full = body_json(d().get("/api/v1/trials/" + std::to_string(t["id"].get<int>())));
  EXPECT_EQ(full["metrics"], t["metrics"]);
}

TEST_F(TrialsApi, SimulateWithFeedforwardLowersTheError) {
  // Acceleration feedforward with the true mass: much smaller error than none.
  const Json s = body_json(d().get("/api/v1/references/" + std::to_string(ref_id_) + "/signals"));
  Json uff = Json::array();
  for (const auto& a : s["acceleration"]) uff.push_back(25.0 * a.get<double>());
  const Json none = body_json(d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}}));
  const Json with = body_json(d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}, {"feedforward", uff}}));
  EXPECT_LT(with["metrics"]["max"].get<double>(), 0.2 * none["metrics"]["max"].get<double>());
  EXPECT_EQ(with["applied"]["feedforward"], "explicit");
}

TEST_F(TrialsApi, UploadedJsonTrialReadsBackBitExact) {
  const Json s = body_json(d().get("/api/v1/references/" + std::to_string(ref_id_) + "/signals"));
  const std::size_t N = s["position"].size();
  Json e = Json::array(), ufb = Json::array();
  for (std::size_t k = 0; k < N; ++k) {
    e.push_back(1e-9 * std::sin(0.01 * static_cast<double>(k)) + 1e-300 * static_cast<double>(k % 3));
    ufb.push_back(std::cos(0.003 * static_cast<double>(k)) / 3.0);
  }
  const auto r = d().post_json(axis_path("/trials"), {{"reference_id", ref_id_}, {"signals", {{"e", e}, {"u_fb", ufb}}}, {"applied", {{"note", "lab run 7"}}}});
  ASSERT_EQ(r->status, 201) << r->body;
  const Json t = body_json(r);
  EXPECT_EQ(t["source"], "lab");
  EXPECT_EQ(t["applied"]["note"], "lab run 7");
  const Json back = body_json(d().get("/api/v1/trials/" + std::to_string(t["id"].get<int>()) + "/signals"));
  for (std::size_t k = 0; k < N; ++k) {
    const double a = back["e"][k].get<double>(), b = e[k].get<double>();
    ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "sample " << k;
    ASSERT_EQ(back["u_fb"][k].get<double>(), ufb[k].get<double>());
    // y = r − e from the reference
    ASSERT_EQ(back["y"][k].get<double>(), s["position"][k].get<double>() - b);
  }
}

TEST_F(TrialsApi, CsvUploadAndDownload) {
  std::string csv = "t,y,e,u_fb\n";
  for (int k = 0; k < 100; ++k) {
    csv += std::to_string(k * 2e-4) + "," + std::to_string(0.001 * k) + "," + std::to_string(1e-6 * (k % 7)) + ",0.5\n";
  }
  const auto r = d().post(axis_path("/trials"), csv, "text/csv");
  ASSERT_EQ(r->status, 201) << r->body;
  const int id = body_json(r)["id"];
  const auto down = d().get("/api/v1/trials/" + std::to_string(id) + "/signals", {{"Accept", "text/csv"}});
  ASSERT_EQ(down->status, 200);
  EXPECT_EQ(down->body.substr(0, down->body.find('\n')), "t,r,y,e,u_fb");
  // Row k = 1 parses back to the uploaded doubles exactly, with r = y + e.
  const std::size_t l1 = down->body.find('\n') + 1;
  const std::string row = down->body.substr(l1 + down->body.substr(l1).find('\n') + 1);
  std::vector<double> cells;
  std::size_t pos = 0;
  for (int i = 0; i < 5; ++i) {
    cells.push_back(std::stod(row.substr(pos)));
    pos = row.find_first_of(",\n", pos) + 1;
  }
  const double y = std::stod("0.001000"), e = std::stod("0.000001");
  EXPECT_EQ(cells[0], 2e-4);
  EXPECT_EQ(cells[1], y + e);
  EXPECT_EQ(cells[2], y);
  EXPECT_EQ(cells[3], e);
  EXPECT_EQ(cells[4], 0.5);
  // Bad CSV: a non-number, a ragged line, a wrong sample time, an unknown column.
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "e,y\n1,2\nx,3\n", "text/csv"), 400, "csv"));
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "e,y\n1,2\n3\n", "text/csv"), 400, "csv"));
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "t,e,y\n0,1,2\n0.5,1,2\n", "text/csv"), 400, "csv.t"));
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "e,z\n1,2\n", "text/csv"), 400, "csv.header"));
}

TEST_F(TrialsApi, RejectedUploadsChangeNothing) {
  const int before = trial_count();
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/trials"), {{"signals", {{"e", {1.0, 2.0}}, {"y", {1.0}}}}}), 400, "signals.y"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/trials"), {{"signals", {{"y", {1.0}}}}}), 400, "signals.e"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/trials"), {{"signals", {{"e", {{1.0}, {2.0}}}, {"y", {1.0}}}}}), 400, "signals.e"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/trials"), {{"reference_id", 987654}, {"signals", {{"e", {1.0}}}}}), 422, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/trials"), {{"reference_id", ref_id_}, {"signals", {{"e", {1.0, 2.0}}}}}), 400, "signals.e"));
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "{\"signals\":{\"e\":[1,NaN]}}", "application/json"), 400));
  EXPECT_TRUE(is_problem(d().post(axis_path("/trials"), "<xml/>", "application/xml"), 415));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/simulate"), {{"reference_id", 987654}}), 422, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}, {"feedforward", {1.0, 2.0}}}), 400, "feedforward"));
  EXPECT_TRUE(is_problem(d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}, {"bogus", 1}}), 400, "bogus"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes/987654/simulate", {{"reference_id", ref_id_}}), 404));
  EXPECT_EQ(trial_count(), before);
}

TEST_F(TrialsApi, TrialListFiltersBySourceAndReference) {
  d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}});
  const Json sims = body_json(d().get(axis_path("/trials?source=sim")));
  for (const auto& t : sims["items"]) EXPECT_EQ(t["source"], "sim");
  const Json byref = body_json(d().get(axis_path("/trials?reference_id=" + std::to_string(ref_id_))));
  for (const auto& t : byref["items"]) EXPECT_EQ(t["reference_id"], ref_id_);
  EXPECT_TRUE(is_problem(d().get(axis_path("/trials?source=moon")), 400, "source"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes/987654/trials"), 404));
}

TEST(Daemon, StopsCleanlyOnSigtermAndKeepsItsData) {
  char tmpl[] = "/tmp/fftune-restart-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  int axis = 0;
  {
    Daemon d("", dir);
    axis = body_json(d.post_json("/api/v1/axes", {{"name", "persist"}, {"preset", "feng-piezo"}}))["id"];
    const int status = d.stop();
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << d.log();
    EXPECT_NE(d.log().find("stopped"), std::string::npos);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/fftune.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "ok");
  sqlite3_finalize(st);
  sqlite3_close(db);
  Daemon again("", dir);
  EXPECT_EQ(body_json(again.get("/api/v1/axes/" + std::to_string(axis)))["name"], "persist");
  again.stop();
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(Daemon, RejectsOversizedBodiesWithProblemJson) {
  Daemon d("--max-body-mb 1");
  const std::string big(2 << 20, ' ');
  EXPECT_TRUE(is_problem(d.post("/api/v1/references", "{" + big + "}", "application/json"), 413));
  EXPECT_EQ(d.get("/api/v1/health")->status, 200);
}

}  // namespace
}  // namespace fftune::testing

namespace fftune::testing {
namespace {

// curl -d sends a JSON body as a form (application/x-www-form-urlencoded): it was accepted by
// /axes, /references and /jobs but refused with 415 by trial uploads (and capped at 8 KiB by
// cpp-httplib). Every JSON endpoint now reads it alike.
TEST_F(TrialsApi, AJsonBodySentAsAFormIsReadAsJsonOnEveryEndpoint) {
  const std::size_t n = body_json(d().get("/api/v1/references/" + std::to_string(ref_id_)))["length"];
  Json e = Json::array();
  for (std::size_t k = 0; k < n; ++k) e.push_back(1e-6 * std::sin(0.01 * static_cast<double>(k)));
  const std::string body = Json{{"reference_id", ref_id_}, {"signals", {{"e", e}}}}.dump();
  ASSERT_GT(body.size(), 8192u);
  const auto upload = d().post(axis_path("/trials"), body, "application/x-www-form-urlencoded");
  ASSERT_TRUE(upload);
  EXPECT_EQ(upload->status, 201) << upload->body.substr(0, 300);
  const auto axis = d().post("/api/v1/axes", Json{{"name", "form"}, {"preset", "dai-double-mass"}}.dump(), "application/x-www-form-urlencoded");
  EXPECT_EQ(axis->status, 201) << axis->body.substr(0, 300);
  const auto csv_as_form = d().post(axis_path("/trials?reference_id=" + std::to_string(ref_id_)), "t,e\n0,0\n", "application/x-www-form-urlencoded");
  EXPECT_TRUE(is_problem(csv_as_form, 400)) << csv_as_form->body;
}

// The MA/MSD window is a duration (seed 000's 210 samples at 5 kHz = 42 ms), converted at the
// axis's rate; ?window= (samples) stays.
TEST_F(TrialsApi, TheMovingWindowIsGivenInSecondsOrSamples) {
  const Json trial = body_json(d().post_json(axis_path("/simulate"), {{"reference_id", ref_id_}}));
  const std::string plot = "/api/v1/trials/" + std::to_string(trial["id"].get<int>()) + "/plots/error.png?width=600&height=400";
  const std::string by_default = d().get(plot)->body;
  EXPECT_EQ(d().get(plot + "&window_s=0.042")->body, by_default);  // 42 ms at 5 kHz: 210 samples
  EXPECT_EQ(d().get(plot + "&window=210")->body, by_default);
  EXPECT_EQ(d().get(plot + "&window_s=0.01")->body, d().get(plot + "&window=50")->body);
  EXPECT_NE(d().get(plot + "&window=50")->body, by_default);
  EXPECT_TRUE(is_problem(d().get(plot + "&window=50&window_s=0.01"), 400, "window"));
  EXPECT_TRUE(is_problem(d().get(plot + "&window_s=-1"), 400, "window_s"));
  EXPECT_TRUE(is_problem(d().get(plot + "&window_s=30"), 400, "window_s"));  // 150 000 samples
}

}  // namespace
}  // namespace fftune::testing
