// The pipeline job (seed 000's whole procedure) and the controllers it stores: coefficients and ΔF gain
// against seed 000 and an independent numpy fit, provenance, evaluations, listing, feedforward of
// any reference, plots.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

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
  // The rows without a fit error (zpetc among them) come last, newest first. Other tests of the
  // suite may have stored controllers on dai before this one runs: the checks hold for any set.
  std::vector<int> nulls;
  for (auto& c : by_fit["items"])
    if (c["fit_error"].is_null()) nulls.push_back(c["id"]);
  EXPECT_NE(std::find(nulls.begin(), nulls.end(), zpetc), nulls.end());
  EXPECT_TRUE(std::is_sorted(nulls.rbegin(), nulls.rend())) << "rows without a fit error not newest first";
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
  // The first is the best evaluated controller on dai, found here over the newest-first listing;
  // the pipeline's basis + ΔF is evaluated, so it is not after the nulls.
  int best = -1;
  double best_rms = 0.0;
  for (auto& c : newest["items"])
    if (!c["evaluated_rms"].is_null() && (best < 0 || c["evaluated_rms"].get<double>() < best_rms)) {
      best = c["id"];
      best_rms = c["evaluated_rms"].get<double>();
    }
  EXPECT_EQ(by_rms["items"][0]["id"], best);
  bool pipeline_seen = false;
  for (auto& c : by_rms["items"]) {
    if (c["id"] == pipeline_controller("basis+deltaf")) pipeline_seen = true;
    if (c["evaluated_rms"].is_null()) {
      EXPECT_TRUE(pipeline_seen) << "the evaluated pipeline controller sorted after a null";
    }
  }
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

}  // namespace
}  // namespace fftune::testing
