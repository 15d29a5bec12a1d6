// API tests of the feedforward job kinds (pipeline, ff_fit, deltaf_search, evaluate, iv_tuning,
// mdi_ilc, compare), of /controllers and of their plots, against a real fftuned on loopback.
// Truths used: seed 000 sec. V-A's numbers (checked against an independent numpy fit), closed-form
// targets built here from the reference's own derivatives, and a ΔF filter run here by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

const Json kTrajectoryOne = {{"name", "traj one"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.6},     {"acceleration", 30.0}, {"jerk", 2000.0},      {"snap", 6e6},
                             {"lead_in", 0.01},     {"dwell", 0.05}};
const Json kTrajectoryTwo = {{"name", "traj two"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                             {"velocity", 0.7},     {"acceleration", 25.0}, {"jerk", 2500.0},      {"snap", 6e6},
                             {"lead_in", 0.01},     {"dwell", 0.05}};
// Seed 003's triangles on the 10 kHz piezo: two of the same length (NOILC carries its signal from
// one to the next) but other period and amplitude.
const Json kTriangleOne = {{"name", "triangle one"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1},
                           {"amplitude", 2e-6},      {"periods", 2},        {"delay", 0.01},      {"dwell", 0.03}};
const Json kTriangleTwo = {{"name", "triangle two"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.05},
                           {"amplitude", 3e-6},      {"periods", 4},        {"delay", 0.01},      {"dwell", 0.03}};

// seed 000 sec. V-A: 25 kg, 0.01, 2.16e-6; an independent numpy least squares on the same ILC
// signal gives these (the daemon's own values agree to 1e-4).
constexpr double kNumpyAcceleration = 24.9997, kNumpyJerk = 0.009934, kNumpySnap = 2.127e-6;

std::vector<double> doubles(const Json& a) { return a.get<std::vector<double>>(); }

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double rms(const std::vector<double>& v) {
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
  /// Submits a job and waits for its terminal state.
  Json run_job(const std::string& kind, const Json& params) const {
    const auto r = d().post_json("/api/v1/jobs", {{"kind", kind}, {"params", params}});
    EXPECT_TRUE(r && r->status == 202) << kind << ": " << (r ? r->body : "no response");
    if (!r || r->status != 202) return Json::object();
    return get(id_path("jobs", body_json(r)["id"], "?wait=60"));
  }
  /// As run_job, expecting success.
  Json succeeded(const std::string& kind, const Json& params) const {
    const Json j = run_job(kind, params);
    EXPECT_EQ(j.value("status", ""), "succeeded") << j.dump().substr(0, 2000);
    return j;
  }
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
Daemon* FfApiTest::daemon_ = nullptr;
int FfApiTest::dai_ = 0, FfApiTest::feng_ = 0, FfApiTest::pkm_ = 0, FfApiTest::t1_ = 0, FfApiTest::t2_ = 0, FfApiTest::tri1_ = 0,
    FfApiTest::tri2_ = 0, FfApiTest::star_ = 0;
Json FfApiTest::pipeline_;

// ---- pipeline and controllers ------------------------------------------------------------------

TEST_F(FfApiTest, PipelineOnDaiReproducesSeed000CoefficientsAndDeltaFGain) {
  Json& job = pipeline();
  ASSERT_EQ(job.value("status", ""), "succeeded");
  Json& r = job["result"];
  EXPECT_NEAR(r["coefficients"]["acceleration"].get<double>(), kNumpyAcceleration, 1e-3 * kNumpyAcceleration);
  EXPECT_NEAR(r["coefficients"]["jerk"].get<double>(), kNumpyJerk, 1e-3 * kNumpyJerk);
  EXPECT_NEAR(r["coefficients"]["snap"].get<double>(), kNumpySnap, 1e-3 * kNumpySnap);
  EXPECT_EQ(r["reference_ids"], Json({t1_, t2_}));
  // stage rms per (name, reference)
  std::map<std::pair<std::string, int>, double> stage;
  for (auto& s : r["stages"]) stage[{s["name"].get<std::string>(), s["reference_id"].get<int>()}] = s["rms"].get<double>();
  for (int ref : {t1_, t2_}) {
    SCOPED_TRACE("reference " + std::to_string(ref));
    ASSERT_TRUE(stage.count({"no_feedforward", ref}) && stage.count({"basis", ref}) && stage.count({"basis+deltaf", ref}));
    const double none = stage[{"no_feedforward", ref}], basis = stage[{"basis", ref}], deltaf = stage[{"basis+deltaf", ref}];
    EXPECT_LT(basis, 1e-2 * none);
    EXPECT_LT(deltaf, 0.1 * basis);
  }
  EXPECT_TRUE(r["deltaf"]["best"].is_object());
  EXPECT_TRUE(r["deltaf"]["best"]["stable"].get<bool>());
  EXPECT_GT(r["deltaf"]["candidates_evaluated"].get<int>(), 1000);  // d 0…15 × m 0…20 × n 0…20
}

// The job page's basis-fit figures are forces in the axis's input unit, as the ΔF section's are.
TEST_F(FfApiTest, PipelineReportGivesTheFitsRmsInTheAxisInputUnit) {
  // Its last progress message names what it did last: the one further reference.
  EXPECT_EQ(pipeline()["message"], "evaluated on other reference 1 of 1");
  const auto page = d().get("/reports/jobs/" + std::to_string(pipeline()["id"].get<int>()));
  ASSERT_EQ(page->status, 200);
  const std::string html = html_unescape(page->body);
  // What it recommends and why, with the ΔF's pole radius (seed 000's search: margin 0).
  EXPECT_NE(html.find("recommended controller</dt><dd>basis+deltaf: basis + ΔF has a lower RMS error"), std::string::npos);
  EXPECT_NE(html.find("largest pole radius 0.999"), std::string::npos);
  const Json& basis = pipeline()["result"]["basis"];
  for (const char* key : {"residual_rms", "target_rms"}) {
    const std::string label = std::string(key) == "residual_rms" ? "residual RMS</dt><dd>" : "ILC signal RMS</dt><dd>";
    const std::size_t at = html.find(label);
    ASSERT_NE(at, std::string::npos) << label;
    const std::string value = html.substr(at + label.size(), html.find("</dd>", at) - at - label.size());
    EXPECT_EQ(value.substr(value.size() - 2), " N") << value;
    EXPECT_NEAR(std::stod(value), basis[key].get<double>(), 1e-3 * basis[key].get<double>()) << value;
  }
}

// The ΔF controller's page lists B and A with B's unit (N per m/s⁴ of planned snap) and its fit
// error in N, each coefficient as the controller JSON has it.
TEST_F(FfApiTest, DeltaFControllerPageListsBothPolynomialsWithUnits) {
  const int id = pipeline_controller("basis+deltaf");
  Json c = get(id_path("controllers", id));
  const auto page = d().get("/reports/controllers/" + std::to_string(id));
  ASSERT_EQ(page->status, 200);
  const std::string html = html_unescape(page->body);
  const auto value_of = [&](const std::string& label) {
    const std::size_t at = html.find(label + "</dt><dd>");
    if (at == std::string::npos) return std::string("(no " + label + ")");
    const std::size_t begin = at + label.size() + 9;
    return html.substr(begin, html.find("</dd>", begin) - begin);
  };
  ASSERT_EQ(c["definition"]["deltaf"]["input"], "snap");
  for (const auto& [label, key] : {std::pair<std::string, std::string>{"B(z) coefficients b₀ … b_m (N s⁴/m)", "b"}, {"A(z) coefficients 1, a₁ … a_n", "a"}}) {
    const std::string shown = value_of(label);
    Json& coefficients = c["definition"]["deltaf"][key];
    ASSERT_TRUE(coefficients.is_array()) << key;
    std::size_t count = 0, at = 0;
    for (std::size_t next = 0; at != std::string::npos; ++count, at = next == std::string::npos ? next : next + 2) {
      next = shown.find(", ", at);
      const double v = std::stod(shown.substr(at, next == std::string::npos ? std::string::npos : next - at));
      ASSERT_LT(count, coefficients.size()) << label;
      EXPECT_NEAR(v, coefficients[count].get<double>(), 1e-5 * std::abs(coefficients[count].get<double>())) << label << " " << count;
    }
    EXPECT_EQ(count, coefficients.size()) << label;
  }
  const std::string fit = value_of("fit error (RMS)");
  EXPECT_EQ(fit.substr(fit.size() - 2), " N") << fit;
  EXPECT_NEAR(std::stod(fit), c["fit_error"].get<double>(), 1e-3 * c["fit_error"].get<double>());
}

TEST_F(FfApiTest, PipelineStoresBothControllersWithProvenanceAndEvaluations) {
  Json& job = pipeline();
  ASSERT_EQ(job.value("status", ""), "succeeded");
  Json& r = job["result"];
  ASSERT_TRUE(r["controller_ids"].contains("basis") && r["controller_ids"].contains("basis+deltaf")) << r["controller_ids"];
  for (const std::string kind : {"basis", "basis+deltaf"}) {
    SCOPED_TRACE(kind);
    Json c = get(id_path("controllers", r["controller_ids"][kind]));
    EXPECT_EQ(c["kind"], kind);
    EXPECT_EQ(c["axis_id"], dai_);
    EXPECT_EQ(c["provenance"]["job_id"], job["id"]);
    EXPECT_EQ(c["job_id"], job["id"]);
    ASSERT_TRUE(c["fit_error"].is_number());
    EXPECT_GE(c["fit_error"].get<double>(), 0.0);
    EXPECT_EQ(c["definition"]["kind"], kind);
    EXPECT_EQ(c["definition"]["basis"]["terms"], Json({"acceleration", "jerk", "snap"}));
    EXPECT_EQ(c["definition"].contains("deltaf"), kind == "basis+deltaf");
    // One evaluation per reference of the pipeline, with the stage's rms (other tests may add more).
    EXPECT_EQ(c["evaluation_count"].get<std::size_t>(), c["evaluations"].size());
    int from_pipeline = 0;
    for (auto& e : c["evaluations"]) {
      if (e["job_id"] != job["id"]) continue;
      ++from_pipeline;
      bool found = false;
      for (auto& s : r["stages"]) {
        if (s["name"] == kind && s["reference_id"] == e["reference_id"]) {
          EXPECT_DOUBLE_EQ(e["rms"].get<double>(), s["rms"].get<double>());
          EXPECT_DOUBLE_EQ(e["max"].get<double>(), s["max"].get<double>());
          found = true;
        }
      }
      EXPECT_TRUE(found) << e;
    }
    EXPECT_EQ(from_pipeline, 2) << c["evaluations"];
    // The newest evaluation's rms is the controller's.
    EXPECT_DOUBLE_EQ(c["evaluated_rms"].get<double>(), c["evaluations"].back()["rms"].get<double>());
    EXPECT_TRUE(is_png(d().get(id_path("controllers", c["id"], "/plots/bode.png"))));
  }
}

TEST_F(FfApiTest, ControllerListSortsAndFiltersWithNullsLast) {
  pipeline();
  // A controller without a fit error on the same axis: a fixed model inverse from compare.
  Json cmp = succeeded("compare", {{"axis_id", dai_}, {"methods", {"zpetc"}}, {"schedule", {{{"reference_id", t1_}, {"iterations", 1}}}}});
  ASSERT_TRUE(cmp["result"]["controller_ids"].contains("zpetc")) << cmp.dump().substr(0, 1000);
  const int zpetc = cmp["result"]["controller_ids"]["zpetc"];
  Json by_fit = get(id_path("axes", dai_, "/controllers?sort=fit_error&limit=100"));
  ASSERT_GE(by_fit["items"].size(), 3u);
  EXPECT_EQ(by_fit["total"].get<std::size_t>(), by_fit["items"].size());
  bool seen_null = false;
  double last = -1.0;
  for (auto& c : by_fit["items"]) {
    if (c["fit_error"].is_null()) {
      seen_null = true;
      continue;
    }
    EXPECT_FALSE(seen_null) << "a fit_error after a null: " << by_fit["items"].dump().substr(0, 2000);
    EXPECT_GE(c["fit_error"].get<double>(), last);
    last = c["fit_error"].get<double>();
  }
  EXPECT_TRUE(seen_null);
  EXPECT_EQ(by_fit["items"].back()["id"], zpetc);
  Json newest = get(id_path("axes", dai_, "/controllers?sort=newest&limit=100"));
  for (std::size_t i = 1; i < newest["items"].size(); ++i) EXPECT_GT(newest["items"][i - 1]["id"].get<int>(), newest["items"][i]["id"].get<int>());
  Json by_rms = get(id_path("axes", dai_, "/controllers?sort=evaluated_rms&limit=100"));
  seen_null = false;
  last = -1.0;
  for (auto& c : by_rms["items"]) {
    if (c["evaluated_rms"].is_null()) {
      seen_null = true;
      continue;
    }
    EXPECT_FALSE(seen_null);
    EXPECT_GE(c["evaluated_rms"].get<double>(), last);
    last = c["evaluated_rms"].get<double>();
  }
  // The best evaluated controller on dai is the pipeline's basis + ΔF.
  EXPECT_EQ(by_rms["items"][0]["id"], pipeline_controller("basis+deltaf"));
  Json only_basis = get(id_path("axes", dai_, "/controllers?kind=basis"));
  ASSERT_GE(only_basis["total"].get<int>(), 1);
  for (auto& c : only_basis["items"]) EXPECT_EQ(c["kind"], "basis");
  EXPECT_TRUE(is_problem(d().get(id_path("axes", dai_, "/controllers?sort=bogus")), 400, "sort"));
  EXPECT_TRUE(is_problem(d().get(id_path("axes", 987654, "/controllers")), 404));
}

TEST_F(FfApiTest, BasisControllerFeedforwardIsThetaTimesPlannedDerivativesOfAnyReference) {
  const int id = pipeline_controller("basis");
  Json c = get(id_path("controllers", id));
  Json& basis = c["definition"]["basis"];
  ASSERT_EQ(basis["alignment"], "planned");
  Json ref = get(id_path("references", t2_));
  Json sig = signals(t2_);
  const auto r = d().post_json(id_path("controllers", id, "/feedforward"), {{"reference_id", t2_}});
  ASSERT_EQ(r->status, 200) << r->body;
  Json ff = body_json(r);
  const std::size_t N = ref["length"].get<std::size_t>();
  EXPECT_EQ(ff["length"].get<std::size_t>(), N);
  EXPECT_DOUBLE_EQ(ff["sample_time"].get<double>(), 2e-4);
  const std::vector<double> u = doubles(ff["u_ff"]);
  ASSERT_EQ(u.size(), N);
  // The independent computation: u(k) = Σ_t θ_t d^{(t)}(k) from the reference's own signals.
  std::vector<std::vector<double>> columns;
  for (auto& t : basis["terms"]) columns.push_back(doubles(sig[t.get<std::string>()]));
  const std::vector<double> theta = doubles(basis["coefficients"]);
  ASSERT_EQ(theta.size(), columns.size());
  int mismatches = 0;
  for (std::size_t k = 0; k < N; ++k) {
    double expected = 0.0, scale = 0.0;
    for (std::size_t t = 0; t < theta.size(); ++t) {
      expected += theta[t] * columns[t][k];
      scale += std::abs(theta[t] * columns[t][k]);
    }
    if (std::abs(u[k] - expected) > 1e-9 * scale && ++mismatches <= 5) ADD_FAILURE() << "k " << k << ": " << u[k] << " != " << expected;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(max_abs(u), 100.0);  // ~25 kg × 25 m/s²: not a trivially zero signal
  // CSV: a header and one row per sample, the same numbers.
  httplib::Client client("127.0.0.1", d().port());
  const auto csv = client.Post(id_path("controllers", id, "/feedforward").c_str(), {{"Accept", "text/csv"}},
                               Json{{"reference_id", t2_}}.dump(), "application/json");
  ASSERT_TRUE(csv);
  ASSERT_EQ(csv->status, 200) << csv->body.substr(0, 300);
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv");
  std::istringstream lines(csv->body);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line, "t,u_ff");
  std::size_t rows = 0;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    if (rows < N) {
      EXPECT_DOUBLE_EQ(std::stod(line.substr(comma + 1)), u[rows]) << "row " << rows;
    }
    ++rows;
  }
  EXPECT_EQ(rows, N);
}

TEST_F(FfApiTest, EveryListedPipelinePlotRenders) {
  Json& job = pipeline();
  ASSERT_TRUE(job["result"]["plots"].is_array());
  ASSERT_FALSE(job["result"]["plots"].empty());
  for (auto& name : job["result"]["plots"]) {
    EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/" + name.get<std::string>() + ".png")))) << name;
  }
  EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/errors.png?reference=1"))));
  EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], "/plots/spectrum.png?reference=1"))));
  // reference is an index into the job's two reference_ids.
  for (const char* bad : {"2", "-1", "abc", "1x", ""})
    EXPECT_TRUE(is_problem(d().get(id_path("jobs", job["id"], std::string("/plots/errors.png?reference=") + bad)), 400, "reference")) << bad;
  EXPECT_TRUE(is_problem(d().get(id_path("jobs", job["id"], "/plots/nonsense.png")), 404));
}

// A pipeline on references that start and end moving runs on padded references (issue 18
// item 4): every signal of the training reference is the padded length, so every plot renders
// (deltaf_fit once plotted ΔF on the reference as given against the padded residual: a 400).
TEST_F(FfApiTest, EveryPipelinePlotRendersOnPaddedReferences) {
  auto moving = [&](double v) {
    return body_json(d().post_json("/api/v1/references", {{"name", "moving"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06},
                                                          {"velocity", v}, {"acceleration", 30}, {"jerk", 2000}, {"snap", 6e6}}))["id"].get<int>();
  };
  Json job = succeeded("pipeline", {{"axis_id", dai_}, {"reference_id", moving(0.6)}, {"evaluate_reference_ids", {moving(0.7)}},
                                    {"d", {0, 8}}, {"m", {0, 8}}, {"n", {0, 2}}});
  Json& r = job["result"];
  ASSERT_GT(r["padding"]["lead_in_samples"].get<int>(), 0) << r["padding"].dump();
  const std::string base = id_path("jobs", job["id"], "/");
  const std::int64_t padded = body_json(d().get(base + "signals/residual_signal"))["length"];
  for (const char* sig : {"ilc_signal", "basis_fit", "deltaf_output", "reference", "error_basis_0"})
    EXPECT_EQ(body_json(d().get(base + "signals/" + sig))["length"].get<std::int64_t>(), padded) << sig;
  for (auto& name : r["plots"]) EXPECT_TRUE(is_png(d().get(base + "plots/" + name.get<std::string>() + ".png"))) << name;
  EXPECT_TRUE(is_png(d().get(base + "plots/errors.png?reference=1")));
}

// ---- ff_fit -----------------------------------------------------------------------------------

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

// ---- deltaf_search ----------------------------------------------------------------------------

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

// ---- evaluate ---------------------------------------------------------------------------------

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

// ---- iterative tuning on the piezo ------------------------------------------------------------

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
  // With the position term (seed 003's C_3) it is not diverged and names its terms.
  Json with = succeeded("iv_tuning", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 4}, {"terms", {"position", "velocity", "acceleration", "jerk"}}});
  EXPECT_EQ(with["result"]["status"], "completed") << with["result"]["reason"];
  EXPECT_EQ(with["result"]["terms"], Json({"position", "velocity", "acceleration", "jerk"}));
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

TEST_F(FfApiTest, CompareOnFengPiezoGivesRmsAndMaxPerMethodAndIteration) {
  const std::vector<std::string> methods{"zpetc", "noilc", "mdi_ls", "basis_ls"};
  Json job = succeeded("compare", {{"axis_id", feng_},
                                         {"methods", methods},
                                         {"schedule", {{{"reference_id", tri1_}, {"iterations", 3}}, {{"reference_id", tri2_}, {"iterations", 3}}}}});
  Json& r = job["result"];
  EXPECT_EQ(r["methods"], Json(methods));
  ASSERT_EQ(r["iterations"].size(), 6u);
  const std::set<std::string> expected(methods.begin(), methods.end());
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    Json& row = r["iterations"][i];
    EXPECT_EQ(row["reference_id"], i < 3 ? tri1_ : tri2_);
    if (i > 0) {
      EXPECT_GT(row["iteration"].get<int>(), r["iterations"][i - 1]["iteration"].get<int>());
    }
    for (const char* what : {"rms", "max"}) {
      std::set<std::string> keys;
      for (const auto& [k, v] : row[what].items()) {
        keys.insert(k);
        ASSERT_TRUE(v.is_number()) << what << " " << k << ": " << v;
        EXPECT_TRUE(std::isfinite(v.get<double>()) && v.get<double>() >= 0.0) << what << " " << k;
      }
      EXPECT_EQ(keys, expected) << what;
    }
    for (const auto& m : methods) EXPECT_LE(row["rms"][m].get<double>(), row["max"][m].get<double>()) << m;
    // Every method within the piezo amplifier's ±5 V, NOILC included (its wu chosen for it).
    for (const auto& m : methods) {
      EXPECT_LT(row["max_u"][m].get<double>(), 5.0) << m;
      EXPECT_EQ(row["saturated_samples"][m], 0) << m;
    }
  }
  EXPECT_EQ(r["noilc_weights"]["chosen_within_range"], true);
  EXPECT_GT(r["noilc_weights"]["wu"].get<double>(), 0.0);
  EXPECT_EQ(r["noilc_weights"]["within"], true);
  // Learning on a repeated reference lowers NOILC's error; MDI-LS (seed 003 Table 1) ends far below feedback alone.
  EXPECT_LT(r["iterations"][2]["rms"]["noilc"].get<double>(), r["iterations"][0]["rms"]["noilc"].get<double>());
  EXPECT_LT(r["iterations"][5]["rms"]["mdi_ls"].get<double>(), 0.1 * r["iterations"][0]["rms"]["mdi_ls"].get<double>());
  // Controllers for the methods that have one (NOILC learns a signal, not a controller).
  for (const char* m : {"zpetc", "mdi_ls", "basis_ls"}) {
    ASSERT_TRUE(r["controller_ids"].contains(m)) << r["controller_ids"];
    EXPECT_EQ(get(id_path("controllers", r["controller_ids"][m]))["axis_id"], feng_);
  }
  EXPECT_FALSE(r["controller_ids"].contains("noilc"));
  for (const char* plot : {"iterations", "errors", "bode"}) EXPECT_TRUE(is_png(d().get(id_path("jobs", job["id"], std::string("/plots/") + plot + ".png")))) << plot;
}

// ---- bad input --------------------------------------------------------------------------------

TEST_F(FfApiTest, BadJobParametersNameTheFieldAndStoreNothing) {
  // A short sampled reference (100 samples) for the n + m + 1 ≥ N check.
  std::vector<double> position(100);
  for (std::size_t k = 0; k < position.size(); ++k) position[k] = 1e-3 * 0.5 * (1.0 - std::cos(M_PI * static_cast<double>(k) / 99.0));
  const auto short_ref = d().post_json("/api/v1/references", {{"name", "short"}, {"sample_time", 2e-4}, {"kind", "samples"}, {"position", position}});
  ASSERT_EQ(short_ref->status, 201) << short_ref->body;
  const int shorty = body_json(short_ref)["id"];
  const std::size_t N = get(id_path("references", t1_))["length"];
  const std::vector<double> target(N, 1e-3), short_target(100, 1e-3);

  const int jobs = job_total(), dai_controllers = controller_total(dai_), feng_controllers = controller_total(feng_);
  const int pkm_controllers = controller_total(pkm_), dai_trials = trial_total(dai_);
  auto submit = [&](const std::string& kind, const Json& params) { return d().post_json("/api/v1/jobs", {{"kind", kind}, {"params", params}}); };
  const Json pipe = {{"axis_id", dai_}, {"reference_id", t1_}};
  auto pipe_with = [&](const std::string& key, const Json& value) {
    Json p = pipe;
    p[key] = value;
    return submit("pipeline", p);
  };
  const Json fit = {{"axis_id", dai_}, {"reference_id", t1_}, {"target", target}};
  auto fit_with = [&](const std::string& key, const Json& value) {
    Json p = fit;
    p[key] = value;
    return submit("ff_fit", p);
  };

  // Unknown values, empty and oversize ranges.
  EXPECT_TRUE(is_problem(pipe_with("input_kind", "jerk"), 400, "params.input_kind"));
  EXPECT_TRUE(is_problem(pipe_with("d", {5, 2}), 400, "params.d"));
  EXPECT_TRUE(is_problem(pipe_with("terms", {"acceleration", "curvature"}), 400, "params.terms[1]"));
  EXPECT_TRUE(is_problem(pipe_with("ilc_iterations", 0), 400, "params.ilc_iterations"));
  EXPECT_TRUE(is_problem(pipe_with("evaluate_reference_ids", {tri1_}), 400, "params.evaluate_reference_ids[0]"));
  EXPECT_TRUE(is_problem(pipe_with("evaluate_reference_ids", {987654}), 422, "params.evaluate_reference_ids[0]"));
  EXPECT_TRUE(is_problem(submit("pipeline", {{"axis_id", dai_}, {"reference_id", shorty}, {"d", {0, 2}}, {"m", {0, 60}}, {"n", {0, 60}}}), 400,
                         "params.m"));
  EXPECT_TRUE(is_problem(submit("deltaf_search", {{"axis_id", dai_}, {"reference_id", shorty}, {"target", short_target},
                                                  {"d", {0, 2}}, {"m", {0, 60}}, {"n", {0, 60}}}),
                         400, "params.m"));
  // The same check when the target is an ILC session's signal: the length is its reference's.
  const auto short_session = d().post_json(id_path("axes", dai_, "/ilc-sessions"), {{"reference_id", shorty}, {"algorithm", "tc_inversion"}});
  ASSERT_EQ(short_session->status, 201) << short_session->body;
  EXPECT_TRUE(is_problem(submit("deltaf_search", {{"ilc_session_id", body_json(short_session)["id"]}, {"d", {0, 2}}, {"m", {0, 60}}, {"n", {0, 60}}}),
                         400, "params.m"));
  // Targets: wrong length, two channels, missing; a stated sample time that is not the axis's.
  EXPECT_TRUE(is_problem(fit_with("target", std::vector<double>(N - 1, 1e-3)), 400, "params.target"));
  EXPECT_TRUE(is_problem(fit_with("target", {target, target}), 400, "params.target"));
  EXPECT_TRUE(is_problem(submit("ff_fit", pipe), 400, "params.target"));
  EXPECT_TRUE(is_problem(fit_with("sample_time", 1e-4), 400, "params.sample_time"));
  EXPECT_TRUE(is_problem(submit("deltaf_search", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", short_target}}), 400, "params.target"));
  // A reference of another sample time (the 10 kHz triangle on the 5 kHz dai).
  EXPECT_TRUE(is_problem(fit_with("reference_id", tri1_), 400, "params.reference_id"));
  EXPECT_TRUE(is_problem(submit("iv_tuning", {{"axis_id", feng_}, {"schedule", {{{"reference_id", tri1_}}, {{"reference_id", t1_}}}}}), 400,
                         "params.schedule[1].reference_id"));
  // A rank-deficient basis.
  EXPECT_TRUE(is_problem(fit_with("terms", {"acceleration", "acceleration"}), 400, "params.terms"));
  EXPECT_TRUE(is_problem(fit_with("terms", Json::array()), 400, "params.terms"));
  // Missing or unknown sources.
  EXPECT_TRUE(is_problem(submit("ff_fit", {{"ilc_session_id", 987654}}), 422, "params.ilc_session_id"));
  EXPECT_TRUE(is_problem(submit("ff_fit", {{"axis_id", 987654}, {"reference_id", t1_}, {"target", target}}), 422, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("ff_fit", {{"axis_id", dai_}, {"reference_id", 987654}, {"target", target}}), 422, "params.reference_id"));
  // The MIMO stage: every feedforward job refuses it, naming the axis.
  const Json star_schedule = {{{"reference_id", star_}, {"iterations", 2}}};
  EXPECT_TRUE(is_problem(submit("pipeline", {{"axis_id", pkm_}, {"reference_id", star_}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("ff_fit", {{"axis_id", pkm_}, {"reference_id", star_}, {"target", {1.0, 2.0}}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("deltaf_search", {{"axis_id", pkm_}, {"reference_id", star_}, {"target", {1.0, 2.0}}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("iv_tuning", {{"axis_id", pkm_}, {"schedule", star_schedule}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("mdi_ilc", {{"axis_id", pkm_}, {"schedule", star_schedule}}), 400, "params.axis_id"));
  EXPECT_TRUE(is_problem(submit("compare", {{"axis_id", pkm_}, {"methods", {"zpetc"}}, {"schedule", star_schedule}}), 400, "params.axis_id"));
  // Tuning parameters.
  const Json tri_schedule = {{{"reference_id", tri1_}, {"iterations", 2}}};
  EXPECT_TRUE(is_problem(submit("mdi_ilc", {{"axis_id", feng_}, {"schedule", tri_schedule}, {"estimator", "magic"}}), 400, "params.estimator"));
  EXPECT_TRUE(is_problem(submit("mdi_ilc", {{"axis_id", feng_}, {"schedule", tri_schedule}, {"taps", 0}}), 400, "params.taps"));
  EXPECT_TRUE(is_problem(submit("iv_tuning", {{"axis_id", feng_}, {"schedule", tri_schedule}, {"u_limit", -1.0}}), 400, "params.u_limit"));
  EXPECT_TRUE(is_problem(submit("iv_tuning", {{"axis_id", feng_}, {"schedule", Json::array()}}), 400, "params.schedule"));
  EXPECT_TRUE(is_problem(submit("iv_tuning", {{"axis_id", feng_}, {"schedule", {{{"reference_id", tri1_}, {"iterations", 0}}}}}), 400,
                         "params.schedule[0].iterations"));
  EXPECT_TRUE(is_problem(submit("compare", {{"axis_id", feng_}, {"schedule", tri_schedule}}), 400, "params.methods"));
  EXPECT_TRUE(is_problem(submit("compare", {{"axis_id", feng_}, {"methods", {"zpetc", 3}}, {"schedule", tri_schedule}}), 400, "params.methods[1]"));

  EXPECT_EQ(job_total(), jobs);
  EXPECT_EQ(controller_total(dai_), dai_controllers);
  EXPECT_EQ(controller_total(feng_), feng_controllers);
  EXPECT_EQ(controller_total(pkm_), pkm_controllers);
  EXPECT_EQ(trial_total(dai_), dai_trials);
}

// The noilc job without wu chooses one that keeps the feedforward within the piezo amplifier's
// ±5 V.
TEST_F(FfApiTest, NoilcJobKeepsTheInputWithinTheAmplifiersRange) {
  Json job = succeeded("noilc", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 3}});
  const Json& r = job["result"];
  EXPECT_EQ(r["weights"]["chosen_within_range"], true);
  EXPECT_GT(r["weights"]["wu"].get<double>(), 0.0);
  ASSERT_EQ(r["max_u"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT(r["max_u"][i].get<double>(), 4.0) << i;
    EXPECT_EQ(r["saturated_samples"][i], 0) << i;
  }
  // wu = 0 given: used as given (not chosen), and the update's own input-weight floor
  // (10⁻¹² w_e Σ‖h_k‖², core/ilc/noilc.h) keeps it bounded — measured 0.49 V; before the floor
  // it inverted the trial's end without bound and the stage clipped at 5 V.
  Json raw = succeeded("noilc", {{"axis_id", feng_}, {"reference_id", tri1_}, {"iterations", 3}, {"wu", 0.0}});
  EXPECT_EQ(raw["result"]["weights"]["chosen_within_range"], false);
  EXPECT_LT(raw["result"]["max_u"][1].get<double>(), 5.0);
  EXPECT_EQ(raw["result"]["saturated_samples"][1].get<int>(), 0);
}

TEST_F(FfApiTest, CompareRefusesUnknownOrRepeatedMethodsAtSubmission) {
  const int feng_controllers = controller_total(feng_);
  const int jobs = job_total();
  const Json schedule = {{{"reference_id", tri1_}, {"iterations", 1}}};
  const auto unknown = d().post_json("/api/v1/jobs", {{"kind", "compare"},
                                                      {"params", {{"axis_id", feng_}, {"methods", {"zpetc", "telepathy"}}, {"schedule", schedule}}}});
  EXPECT_TRUE(is_problem(unknown, 400, "params.methods"));
  EXPECT_NE(body_json(unknown).value("detail", "").find("telepathy"), std::string::npos) << unknown->body;
  const auto repeated = d().post_json("/api/v1/jobs", {{"kind", "compare"},
                                                       {"params", {{"axis_id", feng_}, {"methods", {"zpetc", "zpetc"}}, {"schedule", schedule}}}});
  EXPECT_TRUE(is_problem(repeated, 400, "params.methods"));
  EXPECT_EQ(job_total(), jobs);
  EXPECT_EQ(controller_total(feng_), feng_controllers);
}

// Inputs that the submission check lets through today and the job itself refuses when it runs (a
// defect reported to the lead: a 400 at submission would be right). Either way the refusal must
// name the field and store no controller; this accepts both so that it keeps passing once fixed.
TEST_F(FfApiTest, InputsRefusedOnlyWhenTheJobRunsStillNameTheFieldAndStoreNothing) {
  const auto other_length = d().post_json("/api/v1/references", {{"name", "short triangle"}, {"sample_time", 1e-4}, {"kind", "triangle"},
                                                                 {"period", 0.08}, {"amplitude", 2e-6}, {"periods", 2}});
  ASSERT_EQ(other_length->status, 201) << other_length->body;
  const int short_tri = body_json(other_length)["id"];
  const std::vector<double> zeros(get(id_path("references", t1_))["length"].get<std::size_t>(), 0.0);
  struct Case {
    std::string name, kind;
    Json params;
    std::string field;
  };
  const std::vector<Case> cases{
      {"noilc across references of different lengths", "compare",
       {{"axis_id", feng_}, {"methods", {"noilc"}},
        {"schedule", {{{"reference_id", tri1_}, {"iterations", 1}}, {{"reference_id", short_tri}, {"iterations", 1}}}}}, "params.schedule"},
      {"all-zero ΔF target", "deltaf_search", {{"axis_id", dai_}, {"reference_id", t1_}, {"target", zeros}, {"d", {0, 2}}, {"m", {0, 2}}, {"n", {0, 2}}},
       "params.target"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const int controllers = controller_total(c.params["axis_id"]);
    const auto r = d().post_json("/api/v1/jobs", {{"kind", c.kind}, {"params", c.params}});
    ASSERT_TRUE(r);
    if (r->status == 202) {
      Json j = get(id_path("jobs", body_json(r)["id"], "?wait=60"));
      EXPECT_EQ(j["status"], "failed");
      EXPECT_EQ(j.value("error", "").rfind(c.field + ": ", 0), 0u) << j.value("error", "");
    } else {
      EXPECT_TRUE(is_problem(r, 400, c.field));
    }
    EXPECT_EQ(controller_total(c.params["axis_id"]), controllers);
  }
}

// Every plot a controller lists must render (the controller JSON is what report pages and scripts
// follow).
TEST_F(FfApiTest, EveryListedControllerPlotRenders) {
  for (const std::string kind : {"basis", "basis+deltaf"}) {
    Json c = get(id_path("controllers", pipeline_controller(kind)));
    ASSERT_TRUE(c["plots"].is_array());
    EXPECT_FALSE(c["plots"].empty());
    for (auto& name : c["plots"]) {
      EXPECT_TRUE(is_png(d().get(id_path("controllers", c["id"], "/plots/" + name.get<std::string>() + ".png")))) << kind << " " << name;
    }
  }
}

// DESIGN.md "Result fields other programs rely on" names these; the code differs. The lead decides
// whether the code or the design changes; until then they are skipped, not deleted.
TEST_F(FfApiTest, CompareAcceptsEveryMethodTheDesignNames) {
  const std::vector<std::string> methods{"zpetc", "zmetc", "nmpzitc", "noilc", "basis", "iv", "mdi", "ilc"};
  Json job = succeeded("compare", {{"axis_id", feng_}, {"methods", methods}, {"schedule", {{{"reference_id", tri1_}, {"iterations", 2}}}}});
  ASSERT_EQ(job["result"]["iterations"].size(), 2u);
  for (const auto& m : methods) EXPECT_TRUE(job["result"]["iterations"][1]["rms"].contains(m)) << m;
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

TEST_F(FfApiTest, ControllerFeedforwardRefusesOtherSampleTimesAndUnknownIds) {
  const int id = pipeline_controller("basis");
  EXPECT_TRUE(is_problem(d().post_json(id_path("controllers", id, "/feedforward"), {{"reference_id", tri1_}}), 400, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(id_path("controllers", id, "/feedforward"), {{"reference_id", 987654}}), 422, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(id_path("controllers", id, "/feedforward"), Json::object()), 400, "reference_id"));
  EXPECT_TRUE(is_problem(d().post_json(id_path("controllers", 987654, "/feedforward"), {{"reference_id", t1_}}), 404));
  EXPECT_TRUE(is_problem(d().get(id_path("controllers", 987654)), 404));
  EXPECT_TRUE(is_problem(d().get(id_path("controllers", 987654, "/plots/bode.png")), 404));
  EXPECT_TRUE(is_problem(d().get(id_path("controllers", id, "/plots/nyquist.png")), 404));
}

}  // namespace
}  // namespace fftune::testing

namespace fftune::testing {
namespace {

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
