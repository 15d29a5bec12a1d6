// /reports, the lab's history: filters (axis, user, kind, status, date range), pagination of one
// list, and malformed filters answered with the page and a message — against a real fftuned.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// "YYYY-MM-DD" of today (UTC) plus `days`.
std::string utc_day(int days) {
  using namespace std::chrono;
  const year_month_day d{floor<std::chrono::days>(system_clock::now()) + std::chrono::days{days}};
  char b[16];
  std::snprintf(b, sizeof b, "%04d-%02u-%02u", static_cast<int>(d.year()), static_cast<unsigned>(d.month()), static_cast<unsigned>(d.day()));
  return b;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class History : public ::testing::Test {
 protected:
  static constexpr int kDaiTrials = 27;
  static void SetUpTestSuite() {
    daemon_ = new Daemon();
    dai_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}))["id"];
    piezo_ = body_json(daemon_->post_json("/api/v1/axes", {{"name", "piezo <b>x</b>"}, {"preset", "feng-piezo"}}))["id"];
    const int t1 = body_json(daemon_->post_json("/api/v1/references", {{"name", "t1"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01}, {"velocity", 0.2}, {"acceleration", 10}, {"jerk", 1000}, {"snap", 1e6}, {"dwell", 0.01}}))["id"];
    const int tri = body_json(daemon_->post_json("/api/v1/references", {{"name", "tri"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1}, {"amplitude", 2e-6}, {"periods", 1}, {"delay", 0.01}, {"dwell", 0.01}}))["id"];
    for (int i = 0; i < kDaiTrials; ++i) daemon_->post_json("/api/v1/axes/" + std::to_string(dai_) + "/simulate", {{"reference_id", t1}});
    daemon_->post_json("/api/v1/axes/" + std::to_string(piezo_) + "/simulate", {{"reference_id", tri}});
    const int job = body_json(daemon_->post_json("/api/v1/jobs", {{"kind", "compare"}, {"params", {{"axis_id", piezo_}, {"methods", {"zpetc", "mdi_ls"}}, {"schedule", {{{"reference_id", tri}, {"iterations", 2}}}}}}}))["id"];
    const Json done = body_json(daemon_->get("/api/v1/jobs/" + std::to_string(job) + "?wait=60"));
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    compare_job_ = job;
    // Evaluate both controllers on the triangle: MDI first, then ZPETC.
    for (const std::string method : {"mdi_ls", "zpetc"}) {
      const int controller = done["result"]["controller_ids"][method];
      const int e = body_json(daemon_->post_json("/api/v1/jobs", {{"kind", "evaluate"}, {"params", {{"controller_id", controller}, {"reference_ids", {tri}}}}}))["id"];
      const Json r = body_json(daemon_->get("/api/v1/jobs/" + std::to_string(e) + "?wait=60"));
      ASSERT_EQ(r["status"], "succeeded") << r.dump();
      evaluated_rms_.push_back(r["result"]["evaluations"][0]["rms"]);
    }
  }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  static int dai_, piezo_;
  static std::vector<double> evaluated_rms_;  ///< MDI's, then ZPETC's
  static int compare_job_;
  const Daemon& d() const { return *daemon_; }
  /// The page, entities decoded (expecting `status`), and its number of trial rows (each links its
  /// large error plot).
  std::pair<std::string, std::size_t> page(const std::string& query, int status = 200) const {
    const auto r = d().get("/reports" + query);
    EXPECT_TRUE(r) << query;
    if (!r) return {};
    EXPECT_EQ(r->status, status) << query;
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/html; charset=utf-8");
    const std::string text = html_unescape(r->body);
    return {text, count(text, "/plots/error.png?width=1600")};
  }
};
Daemon* History::daemon_ = nullptr;
int History::dai_ = 0, History::piezo_ = 0;
std::vector<double> History::evaluated_rms_;
int History::compare_job_ = 0;

TEST_F(History, OverviewShowsEveryListNewestFirstWithLinksToTheRest) {
  const auto [body, trials] = page("");
  EXPECT_EQ(trials, 10u);  // the overview shows 10 of 30 (27 + 1 simulated, 2 evaluations)
  EXPECT_NE(body.find("Trials (30)"), std::string::npos);
  EXPECT_NE(body.find("section=trials#trials"), std::string::npos);  // "all 28 →"
  EXPECT_NE(body.find("Jobs (3)"), std::string::npos);  // compare and two evaluations
  EXPECT_NE(body.find("Controllers (2)"), std::string::npos);
  EXPECT_NE(body.find("/reports/jobs/"), std::string::npos);
  EXPECT_NE(body.find("/reports/controllers/"), std::string::npos);
  const std::string raw = d().get("/reports")->body;
  EXPECT_NE(raw.find("piezo &lt;b&gt;x&lt;"), std::string::npos);  // names are text
  EXPECT_EQ(raw.find("<b>x</b>"), std::string::npos);
}

TEST_F(History, AxisKindAndStatusFiltersChangeTheListedRows) {
  const std::string piezo = "?axis=" + std::to_string(piezo_);
  const auto [on_piezo, piezo_trials] = page(piezo);
  EXPECT_EQ(piezo_trials, 3u);  // the simulation and the two evaluations
  EXPECT_NE(on_piezo.find("Trials (3)"), std::string::npos);
  EXPECT_NE(on_piezo.find("Axes (1)"), std::string::npos);
  EXPECT_NE(on_piezo.find("<option value=\"" + std::to_string(piezo_) + "\" selected>"), std::string::npos);
  const auto [on_dai, dai_trials] = page("?axis=" + std::to_string(dai_));
  EXPECT_EQ(dai_trials, 10u);
  EXPECT_NE(on_dai.find("Trials (27)"), std::string::npos);
  EXPECT_NE(on_dai.find("Jobs (0)"), std::string::npos);
  // kind: the compare job and the controllers of that kind; trials have no kind.
  const auto [compare, compare_trials] = page("?kind=compare");
  EXPECT_NE(compare.find("Jobs (1)"), std::string::npos);
  EXPECT_NE(page("?kind=evaluate").first.find("Jobs (2)"), std::string::npos);
  EXPECT_NE(compare.find("Controllers (0)"), std::string::npos);
  EXPECT_EQ(compare_trials, 0u);
  EXPECT_NE(compare.find("Trials have no kind"), std::string::npos);
  const auto [mdi, mdi_trials] = page("?kind=mdi");
  EXPECT_NE(mdi.find("Controllers (1)"), std::string::npos);
  EXPECT_NE(mdi.find("Jobs (0)"), std::string::npos);
  // status: jobs and sessions have one; controllers and trials do not.
  const auto [succeeded, s_trials] = page("?status=succeeded");
  EXPECT_NE(succeeded.find("Jobs (3)"), std::string::npos);
  EXPECT_NE(succeeded.find("Controllers have no status"), std::string::npos);
  EXPECT_EQ(s_trials, 0u);
  EXPECT_NE(page("?status=failed").first.find("Jobs (0)"), std::string::npos);
}

TEST_F(History, UserAndDateRangeFilters) {
  EXPECT_EQ(page("?user=local").second, 10u);  // every record is local's until tokens exist
  const std::string xss = "?user=%3Cscript%3Ealert(1)%3C%2Fscript%3E";
  const auto [nobody, none] = page(xss);
  EXPECT_EQ(none, 0u);
  EXPECT_NE(nobody.find("Trials (0)"), std::string::npos);
  const std::string raw = d().get("/reports" + xss)->body;
  EXPECT_EQ(raw.find("<script>alert(1)"), std::string::npos) << "the filter is echoed as text";
  EXPECT_NE(raw.find("&lt;script&gt;alert(1)"), std::string::npos);
  // The range includes whole UTC days: yesterday … tomorrow holds everything, before yesterday nothing.
  const auto [around, around_trials] = page("?from=" + utc_day(-1) + "&to=" + utc_day(1));
  EXPECT_EQ(around_trials, 10u);
  EXPECT_NE(around.find("Trials (30)"), std::string::npos);
  const auto [before, before_trials] = page("?to=" + utc_day(-2));
  EXPECT_EQ(before_trials, 0u);
  EXPECT_NE(before.find("Jobs (0)"), std::string::npos);
  EXPECT_NE(before.find("None match the filter."), std::string::npos);
  EXPECT_EQ(page("?from=" + utc_day(2)).second, 0u);
}

TEST_F(History, OneListIsPaginatedAndKeepsTheFilter) {
  const std::string dai = "?axis=" + std::to_string(dai_) + "&section=trials";
  const auto [first, first_rows] = page(dai);
  EXPECT_EQ(first_rows, 25u);
  EXPECT_EQ(first.find("Jobs ("), std::string::npos);  // only the one list
  EXPECT_NE(first.find("/reports?axis=" + std::to_string(dai_) + "&section=trials&page=2"), std::string::npos);
  EXPECT_NE(first.find("name=\"section\" value=\"trials\""), std::string::npos);  // the form keeps it
  const auto [second, second_rows] = page(dai + "&page=2");
  EXPECT_EQ(second_rows, 2u);
  EXPECT_EQ(page(dai + "&page=3").second, 0u);
  const auto [jobs, jobs_trials] = page("?section=jobs");
  EXPECT_EQ(jobs_trials, 0u);
  EXPECT_NE(jobs.find("Jobs (3)"), std::string::npos);
  EXPECT_EQ(jobs.find("Axes ("), std::string::npos);
}

// The axis timeline: the evaluations in the order they ran, the best RMS so far (the oracle: the
// evaluate jobs' own results), as JSON, CSV and a plot; the axis page shows it and its lists.
TEST_F(History, AxisEvaluationsOverTimeWithTheBestSoFar) {
  ASSERT_EQ(evaluated_rms_.size(), 2u);
  const std::string base = "/api/v1/axes/" + std::to_string(piezo_);
  const Json list = body_json(d().get(base + "/evaluations"));
  ASSERT_EQ(list["items"].size(), 2u);
  EXPECT_EQ(list["items"][0]["kind"], "mdi");
  EXPECT_EQ(list["items"][1]["kind"], "zpetc");
  EXPECT_DOUBLE_EQ(list["items"][0]["rms"].get<double>(), evaluated_rms_[0]);
  EXPECT_DOUBLE_EQ(list["items"][1]["rms"].get<double>(), evaluated_rms_[1]);
  EXPECT_DOUBLE_EQ(list["items"][1]["best_rms_so_far"].get<double>(), std::min(evaluated_rms_[0], evaluated_rms_[1]));
  EXPECT_LT(evaluated_rms_[0], evaluated_rms_[1]);  // MDI (learned) beats ZPETC on the piezo
  const auto csv = d().get(base + "/evaluations?format=csv");
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body.rfind("evaluation_id,created_at,controller_id,kind,source,reference_id,trial_id,job_id,rms,max_abs,best_rms_so_far\n", 0), 0u);
  EXPECT_EQ(count(csv->body, "\n"), 3u);
  EXPECT_EQ(body_json(d().get(base + "/evaluations?limit=1"))["items"].size(), 1u);
  EXPECT_TRUE(is_problem(d().get(base + "/evaluations?limit=0"), 400, "limit"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes/424242/evaluations"), 404));
  const auto png = d().get(base + "/plots/evaluations.png?width=800&height=400");
  ASSERT_EQ(png->status, 200);
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes/" + std::to_string(dai_) + "/plots/evaluations.png"), 404));  // none there
  // The axis page: the figure with its data link, and the axis's lists.
  const std::string piezo_page = html_unescape(d().get("/reports/axes/" + std::to_string(piezo_))->body);
  EXPECT_NE(piezo_page.find(base + "/plots/evaluations.png?width=1000&height=450"), std::string::npos);
  EXPECT_NE(piezo_page.find(base + "/evaluations?format=csv"), std::string::npos);
  EXPECT_NE(piezo_page.find("Jobs (3)"), std::string::npos);
  EXPECT_NE(piezo_page.find("Controllers (2)"), std::string::npos);
  EXPECT_NE(piezo_page.find("None on this axis yet."), std::string::npos);  // no sessions
  const std::size_t compare = piezo_page.find("/reports/compare?controllers=");
  ASSERT_NE(compare, std::string::npos);
  const std::string href = piezo_page.substr(compare, piezo_page.find('"', compare) - compare);
  EXPECT_EQ(d().get(href)->status, 200) << href;
  const std::string dai_page = html_unescape(d().get("/reports/axes/" + std::to_string(dai_))->body);
  EXPECT_EQ(dai_page.find("Evaluated error over time"), std::string::npos);
  EXPECT_NE(dai_page.find("Jobs (0)"), std::string::npos);
}

// Every table of a report page downloads as CSV (the page's URL with ?table=i&format=csv) and
// every figure links its plotted data; both links resolve to CSV.
TEST_F(History, TablesAndFiguresOfAReportPageDownloadAsCsv) {
  const std::string path = "/reports/jobs/" + std::to_string(compare_job_);
  const std::string page = html_unescape(d().get(path)->body);
  std::vector<std::string> links;
  for (std::size_t at = page.find("format=csv"); at != std::string::npos; at = page.find("format=csv", at + 1)) {
    const std::size_t begin = page.rfind('"', at) + 1;
    links.push_back(page.substr(begin, page.find('"', at) - begin));
  }
  std::size_t tables = 0, figures = 0;
  for (const auto& l : links) {
    const auto r = d().get(l);
    ASSERT_TRUE(r) << l;
    EXPECT_EQ(r->status, 200) << l;
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/csv") << l;
    if (l.find("/plots/") != std::string::npos) {
      ++figures;
      EXPECT_EQ(r->body.rfind("panel,x_label,y_label,series,x,y,value\n", 0), 0u) << l;
    } else {
      ++tables;
    }
  }
  EXPECT_GE(tables, 2u);   // RMS and max per iteration, controllers
  EXPECT_GE(figures, 2u);  // iterations and errors
  // Table 0 is the RMS table: its header is the page's first table header, as CSV.
  const std::string csv = d().get(path + "?table=0&format=csv")->body;
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "iteration,reference,zpetc,mdi_ls");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + 2 iterations
  const auto missing = d().get(path + "?table=99&format=csv");
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("no table"), std::string::npos);
}

// A history list downloads as CSV (its newest 1000 rows under the same filter).
TEST_F(History, ListsDownloadAsCsvUnderTheFilter) {
  const auto [page_body, rows] = page("?axis=" + std::to_string(dai_));
  EXPECT_NE(page_body.find("section=trials&format=csv"), std::string::npos);
  EXPECT_NE(page_body.find("section=jobs&format=csv"), std::string::npos);
  const auto trials = d().get("/reports?axis=" + std::to_string(dai_) + "&section=trials&format=csv");
  ASSERT_EQ(trials->status, 200);
  EXPECT_EQ(trials->get_header_value("Content-Type"), "text/csv");
  EXPECT_EQ(trials->body.substr(0, trials->body.find('\n')), "trial,axis,reference,source,samples,rms,max,created_at");
  EXPECT_EQ(std::count(trials->body.begin(), trials->body.end(), '\n'), 1 + kDaiTrials);  // all, not one page
  const auto jobs = d().get("/reports?kind=evaluate&section=jobs&format=csv");
  ASSERT_EQ(jobs->status, 200);
  EXPECT_EQ(jobs->body.substr(0, jobs->body.find('\n')), "id,axis,kind,status,detail,user,created_at");
  EXPECT_EQ(std::count(jobs->body.begin(), jobs->body.end(), '\n'), 3);
  EXPECT_NE(jobs->body.find(",evaluate,succeeded,"), std::string::npos);
  EXPECT_EQ(d().get("/reports?format=csv")->status, 400);  // which list?
}

TEST_F(History, MalformedFiltersGetThePageWithAMessage) {
  const std::pair<std::string, std::string> cases[] = {
      {"?axis=abc", "The axis must be a positive integer; got 'abc'."},
      {"?axis=424242", "There is no axis 424242."},
      {"?from=2026-02-30", "The 'from' date must be a calendar day as YYYY-MM-DD; got '2026-02-30'."},
      {"?to=15.12.2026", "The 'to' date must be a calendar day as YYYY-MM-DD"},
      {"?from=2026-12-16&to=2026-12-15", "The date range is empty"},
      {"?section=bogus", "Unknown section 'bogus'; the sections are ilc-sessions, tuning-sessions, jobs, controllers, trials."},
      {"?section=jobs&page=0", "The page number must be a positive integer; got '0'."},
      {"?kind=" + std::string(101, 'k'), "The kind filter is longer than 100 characters."},
  };
  for (const auto& [query, message] : cases) {
    const auto [body, rows] = page(query, 400);
    EXPECT_NE(body.find(message), std::string::npos) << query << "\n" << body.substr(0, 3000);
    EXPECT_EQ(rows, 0u) << query;
    EXPECT_NE(body.find("<form class=\"filters"), std::string::npos) << "the form stays, to fix the filter";
  }
}

}  // namespace
}  // namespace fftune::testing
