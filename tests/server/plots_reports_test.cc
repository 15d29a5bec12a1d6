// Plots (PNG) and report pages (HTML) served by a real fftuned.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

class PlotsAndReports : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    daemon_ = new Daemon();
    axis_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai <script>alert(1)</script>"}, {"preset", "dai-double-mass"}}))["id"];
    pkm_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "pkm"}, {"preset", "bristow-pkm"}}))["id"];
    const int ref = body_json(daemon_->post_json("/api/v1/references", {{"name", "t1"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.06}, {"velocity", 0.6}, {"acceleration", 30}, {"jerk", 2000}, {"snap", 6e6}, {"dwell", 0.05}}))["id"];
    trial_ = body_json(daemon_->post_json("/api/v1/axes/" + std::to_string(axis_) + "/simulate", {{"reference_id", ref}}))["id"];
    const int star = body_json(daemon_->post_json("/api/v1/references", {{"name", "star"}, {"sample_time", 2.5e-4}, {"kind", "star"}}))["id"];
    pkm_trial_ = body_json(daemon_->post_json("/api/v1/axes/" + std::to_string(pkm_) + "/simulate", {{"reference_id", star}}))["id"];
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static int axis_, pkm_, trial_, pkm_trial_;
  const Daemon& d() const { return *daemon_; }

  static ::testing::AssertionResult is_png(const httplib::Result& r, int width, int height) {
    if (!r || r->status != 200) return ::testing::AssertionFailure() << "status " << (r ? r->status : 0) << " " << (r ? r->body : "");
    if (r->get_header_value("Content-Type") != "image/png") return ::testing::AssertionFailure() << "not image/png";
    const std::vector<unsigned char> bytes(r->body.begin(), r->body.end());
    const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    if (img.empty()) return ::testing::AssertionFailure() << "does not decode";
    if (img.cols != width || img.rows != height) return ::testing::AssertionFailure() << img.cols << "x" << img.rows;
    int ink = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        ink += (p[0] < 200 || p[1] < 200 || p[2] < 200) ? 1 : 0;
      }
    if (ink < width * height / 100) return ::testing::AssertionFailure() << "nearly blank: " << ink << " dark pixels";
    return ::testing::AssertionSuccess();
  }
};
Daemon* PlotsAndReports::daemon_ = nullptr;
int PlotsAndReports::axis_ = 0, PlotsAndReports::pkm_ = 0, PlotsAndReports::trial_ = 0, PlotsAndReports::pkm_trial_ = 0;

TEST_F(PlotsAndReports, TrialErrorPlotHonoursSize) {
  const std::string p = "/api/v1/trials/" + std::to_string(trial_) + "/plots/error.png";
  EXPECT_TRUE(is_png(d().get(p), 1000, 500));
  EXPECT_TRUE(is_png(d().get(p + "?width=640&height=320&window=50"), 640, 320));
  EXPECT_TRUE(is_png(d().get("/api/v1/trials/" + std::to_string(pkm_trial_) + "/plots/error.png"), 1000, 900));  // 3 channels
}

TEST_F(PlotsAndReports, AxisBodePlotSisoAndMimo) {
  EXPECT_TRUE(is_png(d().get("/api/v1/axes/" + std::to_string(axis_) + "/plots/bode.png"), 1000, 900));
  EXPECT_TRUE(is_png(d().get("/api/v1/axes/" + std::to_string(pkm_) + "/plots/bode.png?width=800&height=600"), 800, 600));
}

TEST_F(PlotsAndReports, BadPlotRequests) {
  const std::string p = "/api/v1/trials/" + std::to_string(trial_) + "/plots/";
  EXPECT_TRUE(is_problem(d().get(p + "error.png?width=10"), 400, "width"));
  EXPECT_TRUE(is_problem(d().get(p + "error.png?height=99999"), 400, "height"));
  EXPECT_TRUE(is_problem(d().get(p + "error.png?width=abc"), 400, "width"));
  EXPECT_TRUE(is_problem(d().get(p + "error.png?window=0"), 400, "window"));
  EXPECT_TRUE(is_problem(d().get(p + "bode.png"), 404));
  EXPECT_TRUE(is_problem(d().get(p + "..%2F..%2Fetc%2Fpasswd"), 400));  // encoded slashes: not a canonical path
  EXPECT_TRUE(is_problem(d().get(p + "..etc.passwd"), 404));
  EXPECT_TRUE(is_problem(d().get("/api/v1/trials/999999/plots/error.png"), 404));
}

TEST_F(PlotsAndReports, IndexListsAxesAndTrialsAndEscapesNames) {
  const auto r = d().get("/reports");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(html_unescape(r->body).find("/reports/axes/" + std::to_string(axis_)), std::string::npos);
  EXPECT_EQ(r->body.find("<script>alert(1)</script>"), std::string::npos) << "user text must be escaped";
  EXPECT_NE(r->body.find("&lt;script&gt;alert(1)&lt;"), std::string::npos);
}

TEST_F(PlotsAndReports, AxisPageLinksItsPlotsAndData) {
  const auto r = d().get("/reports/axes/" + std::to_string(axis_));
  ASSERT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("176.08 Hz (PM 44.5°)"), std::string::npos);
  // Every image on the page is served as a PNG.
  int images = 0;
  const std::string tag = "<img src=\"";
  for (std::size_t at = r->body.find(tag); at != std::string::npos; at = r->body.find(tag, at + 1)) {
    const std::size_t begin = at + tag.size();
    const std::string src = html_unescape(r->body.substr(begin, r->body.find('"', begin) - begin));
    const auto png = d().get(src);
    ASSERT_TRUE(png) << src;
    EXPECT_EQ(png->status, 200) << src;
    EXPECT_EQ(png->get_header_value("Content-Type"), "image/png") << src;
    ++images;
  }
  EXPECT_GE(images, 2);  // Bode and the trial's error plot
}

// A double integrator behind 12 samples: its 14 poles are listed as two values with their
// multiplicities, not as fourteen numbers.
TEST_F(PlotsAndReports, AxisPageListsRepeatedRootsWithTheirMultiplicity) {
  const auto created = d().post_json("/api/v1/axes", {{"name", "delayed rigid body"},
                                                      {"sample_time", 1e-3},
                                                      {"plant", {{"type", "tf"}, {"domain", "z"}, {"num", {2.5e-7, 2.5e-7}}, {"den", {1, -2, 1}}, {"delay_samples", 12}}},
                                                      {"feedback", {{"type", "zpk"}, {"zeros", {{0.95, 0}}}, {"poles", {{0.5, 0}}}, {"gain", 4000}}}});
  ASSERT_EQ(created->status, 201) << created->body;
  const auto r = d().get("/reports/axes/" + std::to_string(body_json(created)["id"].get<int>()));
  ASSERT_EQ(r->status, 200);
  const std::string page = html_unescape(r->body);
  EXPECT_NE(page.find("0 (×12), 1 (×2)"), std::string::npos) << "the plant's poles";
  EXPECT_NE(page.find(">-1<"), std::string::npos) << "the plant's zero, once";
  EXPECT_EQ(page.find("0, 0, 0"), std::string::npos);
}

TEST_F(PlotsAndReports, ReportErrorsAreHtmlPages) {
  const auto missing = d().get("/reports/axes/424242");
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("There is no axis 424242"), std::string::npos);
  const auto bad_page = d().get("/reports/axes/" + std::to_string(axis_) + "?page=zero");
  EXPECT_EQ(bad_page->status, 400);
  EXPECT_NE(bad_page->body.find("positive integer"), std::string::npos);
  EXPECT_EQ(d().get("/reports/axes/%3Cscript%3E")->status, 404);
  // A report path no page has is an HTML 404 too (not the API's problem+json), the path as text.
  for (const char* path : {"/reports/nothing", "/reports/jobs/1/extra", "/reports/%3Cscript%3E/1"}) {
    const auto r = d().get(path);
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8") << path;
    EXPECT_NE(r->body.find("There is no report page"), std::string::npos) << path;
    EXPECT_EQ(r->body.find("<script>"), std::string::npos) << path;
  }
}

}  // namespace
}  // namespace fftune::testing
