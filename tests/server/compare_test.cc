// Controllers side by side (GET /api/v1/compare, its errors and plots, /reports/compare) against a
// real fftuned: metrics checked against a slow obvious moving average/std over the errors the
// endpoint hands out, and against the stored evaluations' own numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

class Compare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon();
    const int axis = body_json(daemon_->post_json("/api/v1/axes", {{"name", "piezo"}, {"preset", "feng-piezo"}}))["id"];
    const int other = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    tri_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "tri"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", 2e-6}, {"periods", 1}, {"delay", 0.01}, {"dwell", 0.02}}))["id"];
    tri2_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "tri small"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", 1.5e-6}, {"periods", 1}, {"delay", 0.01}, {"dwell", 0.02}}))["id"];
    slow_ref_ = body_json(daemon_->post_json("/api/v1/references", {{"name", "t1"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01}, {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.01}}))["id"];
    const Json job = run({{"kind", "compare"}, {"params", {{"axis_id", axis}, {"methods", {"zpetc", "mdi", "mdi_ls"}}, {"schedule", {{{"reference_id", tri_}, {"iterations", 3}}}}}}});
    for (const char* m : {"zpetc", "mdi", "mdi_ls"}) ids_.push_back(job["result"]["controller_ids"][m]);
    const Json e = run({{"kind", "evaluate"}, {"params", {{"controller_id", ids_[2]}, {"reference_ids", {tri_}}}}});
    evaluated_ = e["result"]["evaluations"][0];
    const Json dai_job = run({{"kind", "compare"}, {"params", {{"axis_id", other}, {"methods", {"zpetc"}}, {"schedule", {{{"reference_id", slow_ref_}, {"iterations", 1}}}}}}});
    other_axis_controller_ = dai_job["result"]["controller_ids"]["zpetc"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Json run(const Json& body) {
    const int id = body_json(daemon_->post_json("/api/v1/jobs", body))["id"];
    Json j = body_json(daemon_->get("/api/v1/jobs/" + std::to_string(id) + "?wait=60"));
    EXPECT_EQ(j["status"], "succeeded") << j.dump();
    return j;
  }
  static std::string ids(const std::vector<int>& v) {
    std::string s;
    for (int i : v) s += (s.empty() ? "" : ",") + std::to_string(i);
    return s;
  }
  static Daemon* daemon_;
  static int tri_, tri2_, slow_ref_, other_axis_controller_;
  static std::vector<int> ids_;  // zpetc, mdi, mdi_ls
  static Json evaluated_;        // mdi_ls on tri: {trial_id, rms, max}
  const Daemon& d() const { return *daemon_; }
};
Daemon* Compare::daemon_ = nullptr;
int Compare::tri_ = 0, Compare::tri2_ = 0, Compare::slow_ref_ = 0, Compare::other_axis_controller_ = 0;
std::vector<int> Compare::ids_;
Json Compare::evaluated_;

// The oracle: centred windows of W samples truncated at the ends (seed 000 eq. 17–18), by brute force.
std::pair<double, double> slow_ma_msd(const std::vector<double>& e, int w) {
  const int n = static_cast<int>(e.size());
  double ma_max = 0, msd_max = 0;
  for (int k = 0; k < n; ++k) {
    const int lo = std::max(0, k - w / 2), hi = std::min(n, k - w / 2 + w);
    double sum = 0;
    for (int i = lo; i < hi; ++i) sum += e[static_cast<std::size_t>(i)];
    const double ma = sum / (hi - lo);
    double sq = 0;
    for (int i = lo; i < hi; ++i) sq += (e[static_cast<std::size_t>(i)] - ma) * (e[static_cast<std::size_t>(i)] - ma);
    ma_max = std::max(ma_max, std::abs(ma));
    msd_max = std::max(msd_max, std::sqrt(sq / (hi - lo)));
  }
  return {ma_max, msd_max};
}

TEST_F(Compare, MetricsMatchTheErrorsAndTheBestIsTheSmallest) {
  const std::string q = "controllers=" + ids(ids_) + "&reference=" + std::to_string(tri_) + "&window=50";
  const Json c = body_json(d().get("/api/v1/compare?controllers=" + ids(ids_) + "&references=" + std::to_string(tri_) + "&window=50"));
  ASSERT_EQ(c["references"].size(), 1u);
  const Json& cells = c["references"][0]["controllers"];
  ASSERT_EQ(cells.size(), 3u);
  // The errors behind it, one column per controller.
  const auto csv = d().get("/api/v1/compare/errors?" + q);
  ASSERT_EQ(csv->status, 200);
  std::istringstream in(csv->body);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,controller_" + std::to_string(ids_[0]) + ",controller_" + std::to_string(ids_[1]) + ",controller_" + std::to_string(ids_[2]));
  std::vector<std::vector<double>> e(3);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string field;
    std::getline(row, field, ',');
    for (auto& col : e) {
      std::getline(row, field, ',');
      col.push_back(std::stod(field));
    }
  }
  ASSERT_EQ(e[0].size(), 1301u);  // 0.01 + 0.1 + 0.02 s at 10 kHz, both ends
  double best = INFINITY;
  int best_id = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    double sq = 0, mx = 0;
    for (double v : e[i]) sq += v * v, mx = std::max(mx, std::abs(v));
    const double rms = std::sqrt(sq / static_cast<double>(e[i].size()));
    EXPECT_NEAR(cells[i]["rms"].get<double>(), rms, 1e-8 * rms);  // CSV carries 10 digits
    EXPECT_NEAR(cells[i]["max_abs"].get<double>(), mx, 1e-8 * mx);
    const auto [ma, msd] = slow_ma_msd(e[i], 50);
    EXPECT_NEAR(cells[i]["ma"].get<double>(), ma, 1e-7 * msd + 1e-18);
    EXPECT_NEAR(cells[i]["msd"].get<double>(), msd, 1e-7 * msd);
    if (rms < best) best = rms, best_id = ids_[i];
  }
  EXPECT_EQ(c["references"][0]["best"]["rms"], best_id);
  EXPECT_NE(best_id, ids_[0]) << "a learned MDI controller beats ZPETC on the piezo";
  // Deterministic: the same request gives the same numbers (same noise for every run).
  EXPECT_EQ(body_json(d().get("/api/v1/compare?controllers=" + ids(ids_) + "&references=" + std::to_string(tri_) + "&window=50")), c);
  // CSV of the table: a header and one row per controller and reference.
  const auto table = d().get("/api/v1/compare?controllers=" + ids(ids_) + "&references=" + std::to_string(tri_) + "," + std::to_string(tri2_) + "&format=csv");
  ASSERT_EQ(table->status, 200);
  EXPECT_EQ(table->body.rfind("reference_id,reference,controller_id,kind,label,source,trial_id,rms,max_abs,ma,msd,best\n", 0), 0u);
  EXPECT_EQ(std::count(table->body.begin(), table->body.end(), '\n'), 7);
  for (const char* plot : {"errors.png", "spectrum.png"}) {
    const auto png = d().get(std::string("/api/v1/compare/plots/") + plot + "?" + q + "&width=800&height=400");
    ASSERT_EQ(png->status, 200) << plot;
    EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  }
}

TEST_F(Compare, StoredSourceUsesTheNewestEvaluationTrial) {
  const Json c = body_json(d().get("/api/v1/compare?controllers=" + ids(ids_) + "&references=" + std::to_string(tri_) + "&source=stored"));
  const Json& cells = c["references"][0]["controllers"];
  EXPECT_FALSE(cells[0]["evaluated"].get<bool>());
  EXPECT_FALSE(cells[1]["evaluated"].get<bool>());
  ASSERT_TRUE(cells[2]["evaluated"].get<bool>());
  EXPECT_EQ(cells[2]["trial_id"], evaluated_["trial_id"]);
  EXPECT_DOUBLE_EQ(cells[2]["rms"].get<double>(), evaluated_["rms"].get<double>());
  EXPECT_DOUBLE_EQ(cells[2]["max_abs"].get<double>(), evaluated_["max"].get<double>());
  EXPECT_EQ(c["references"][0]["best"]["rms"], ids_[2]);
  // On a reference nobody was evaluated on, the figure has nothing to show.
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare/plots/errors.png?controllers=" + ids(ids_) + "&reference=" + std::to_string(tri2_) + "&source=stored"), 404));
}

TEST_F(Compare, BadRequestsNameTheParameter) {
  const std::string c = "controllers=" + ids(ids_);
  const std::string r = "&references=" + std::to_string(tri_);
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?" + c), 400, "references"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?references=1"), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?controllers=1,x" + r), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?controllers=1,1" + r), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?controllers=1,2,3,4,5,6,7,8,9" + r), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?controllers=424242" + r), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?controllers=" + ids({ids_[0], other_axis_controller_}) + r), 400, "controllers"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?" + c + "&references=424242"), 400, "references"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?" + c + "&references=" + std::to_string(slow_ref_)), 400, "references"));  // 200 µs
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?" + c + r + "&source=lab"), 400, "source"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare?" + c + r + "&window=0"), 400, "window"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare/plots/errors.png?" + c + "&reference=" + std::to_string(tri_) + "," + std::to_string(tri2_)), 400, "reference"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/compare/plots/bode.png?" + c + "&reference=" + std::to_string(tri_)), 404));
}

TEST_F(Compare, ThePageShowsTheTablesBestMarkedAndFiguresThatLoad) {
  const auto r = d().get("/reports/compare?controllers=" + ids(ids_) + "&references=" + std::to_string(tri_) + "," + std::to_string(tri2_));
  ASSERT_EQ(r->status, 200);
  const std::string page = html_unescape(r->body);
  EXPECT_NE(page.find("Controllers side by side on piezo"), std::string::npos);
  EXPECT_NE(page.find("Reference tri (#"), std::string::npos);
  EXPECT_NE(page.find("Reference tri small (#"), std::string::npos);
  std::size_t stars = 0;
  for (std::size_t at = page.find("★"); at != std::string::npos; at = page.find("★", at + 1)) ++stars;
  EXPECT_EQ(stars, 1u + 4u * 2u);  // the legend, then one per metric column and reference
  EXPECT_NE(page.find("download as CSV"), std::string::npos);
  int images = 0;
  const std::string tag = "<img src=\"";
  for (std::size_t at = page.find(tag); at != std::string::npos; at = page.find(tag, at + 1)) {
    const std::size_t begin = at + tag.size();
    const std::string src = page.substr(begin, page.find('"', begin) - begin);
    const auto png = d().get(src);
    ASSERT_TRUE(png) << src;
    EXPECT_EQ(png->status, 200) << src;
    ++images;
  }
  EXPECT_EQ(images, 4);  // errors and spectrum per reference
  const auto bad = d().get("/reports/compare?controllers=1,x&references=1");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(html_unescape(bad->body).find("controllers must be positive ids separated by commas; 'x' is not one"), std::string::npos);
  const auto xss = d().get("/reports/compare?controllers=%3Cscript%3E&references=1");
  EXPECT_EQ(xss->status, 400);
  EXPECT_EQ(xss->body.find("<script>"), std::string::npos);
}

}  // namespace
}  // namespace fftune::testing

namespace fftune::testing {
namespace {

// A lab trial uploaded with applied.controller_id is an evaluation of that controller (issue 21):
// stored, listed with source lab beside the virtual stage's, and what compare?source=stored shows.
TEST_F(Compare, ALabTrialOfAControllerIsAnEvaluationWithSourceLab) {
  const int axis = body_json(d().get("/api/v1/controllers/" + std::to_string(ids_[0])))["axis_id"];
  const std::string evaluations = "/api/v1/axes/" + std::to_string(axis) + "/evaluations";
  const std::size_t before = body_json(d().get(evaluations))["total"];
  const std::size_t n = body_json(d().get("/api/v1/references/" + std::to_string(tri_)))["length"];
  Json e = Json::array();
  for (std::size_t k = 0; k < n; ++k) e.push_back(3e-8 * std::sin(0.02 * static_cast<double>(k)));
  const Json body = {{"reference_id", tri_}, {"signals", {{"e", e}}}, {"applied", {{"controller_id", ids_[0]}, {"rig", "stage 2"}}}};
  const auto stored = d().post_json("/api/v1/axes/" + std::to_string(axis) + "/trials", body);
  ASSERT_EQ(stored->status, 201) << stored->body;
  const Json trial = body_json(stored);
  const Json list = body_json(d().get(evaluations));
  ASSERT_EQ(list["total"].get<std::size_t>(), before + 1);
  const Json& last = list["items"].back();
  EXPECT_EQ(last["source"], "lab");
  EXPECT_EQ(last["controller_id"], ids_[0]);
  EXPECT_EQ(last["trial_id"], trial["id"]);
  EXPECT_DOUBLE_EQ(last["rms"].get<double>(), trial["metrics"]["rms"].get<double>());
  EXPECT_EQ(list["items"].front()["source"], "sim");
  const Json compared = body_json(d().get("/api/v1/compare?controllers=" + std::to_string(ids_[0]) + "&references=" + std::to_string(tri_) + "&source=stored"));
  EXPECT_EQ(compared["references"][0]["controllers"][0]["trial_id"], trial["id"]) << compared.dump().substr(0, 400);
  // A controller of another axis, an unknown one, or no reference: refused, nothing stored.
  const std::size_t trials = body_json(d().get("/api/v1/axes/" + std::to_string(axis) + "/trials"))["total"];
  Json other = body;
  other["applied"]["controller_id"] = other_axis_controller_;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes/" + std::to_string(axis) + "/trials", other), 400, "applied.controller_id"));
  other["applied"]["controller_id"] = 987654;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes/" + std::to_string(axis) + "/trials", other), 422, "applied.controller_id"));
  Json no_reference = body;  // a valid trial (y given), but not of a reference: not an evaluation
  no_reference.erase("reference_id");
  no_reference["signals"]["y"] = e;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes/" + std::to_string(axis) + "/trials", no_reference), 400, "reference_id"));
  EXPECT_EQ(body_json(d().get("/api/v1/axes/" + std::to_string(axis) + "/trials"))["total"], trials);
  EXPECT_EQ(body_json(d().get(evaluations))["total"].get<std::size_t>(), before + 1);
}

}  // namespace
}  // namespace fftune::testing
