// The job-view table (server/api/job_views.h) against the job kinds the daemon registers and
// against a running fftuned:
//  - every registered kind has a row, and the table has no kind the daemon does not run;
//  - every plot a kind's result schema may list (its "plots" enum) is drawn by that kind's row;
//  - a plot a kind does not draw is a 404 that names the plots it does, and a plot whose data
//    the job lacks (no axis, no controller stored) is a 404 saying so.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "server/api/job_views.h"
#include "server/jobs/job_runner.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// name → result schema of every kind, as main() registers them.
std::map<std::string, Json> registered_kinds() {
  std::map<std::string, Json> out;
  with_registrations([&](const server::JobRunner& jobs, const server::Router&) {
    for (const auto& [name, kind] : jobs.kinds()) out[name] = kind.schemas.result;
  });
  return out;
}

TEST(JobViews, EveryKindHasViewsAndNoViewsWithoutAKind) {
  const auto kinds = registered_kinds();
  ASSERT_GE(kinds.size(), 13u);
  std::set<std::string> table;
  for (const auto& k : server::job_view_kinds()) table.insert(k);
  for (const auto& [name, _] : kinds) {
    EXPECT_TRUE(table.count(name)) << "job kind " << name << " has no row in the job-view table (server/api/job_views.cc)";
    const server::JobViews* v = server::job_views(name);
    ASSERT_NE(v, nullptr) << name;
    EXPECT_NE(v->sections, nullptr) << name << " has no report sections";
  }
  for (const auto& name : table) EXPECT_TRUE(kinds.count(name)) << "the job-view table has a row for " << name << ", which no job kind is";
  EXPECT_EQ(server::job_views("no_such_kind"), nullptr);
}

TEST(JobViews, EveryPlotAResultMayListIsDrawnByItsKind) {
  int listed = 0;
  for (const auto& [name, schema] : registered_kinds()) {
    const server::JobViews* v = server::job_views(name);
    ASSERT_NE(v, nullptr) << name;
    const Json props = schema.value("properties", Json::object());
    if (!props.contains("plots")) {
      EXPECT_TRUE(v->plots.empty()) << name << " draws plots its result never lists";
      continue;
    }
    const Json& names = props["plots"]["items"]["enum"];
    ASSERT_TRUE(names.is_array()) << name << ": its result schema's plots are not an enum";
    for (const auto& p : names) {
      ++listed;
      EXPECT_NE(v->plot(p.get<std::string>()), nullptr) << name << " lists plot " << p << " in its result schema but does not draw it";
    }
    // And each drawn plot is one a result may list (spectrum: the pipeline's errors on another
    // scale, documented with errors).
    for (const auto& [plot, _] : v->plots) {
      bool found = plot == "spectrum";
      for (const auto& p : names) found = found || p == plot;
      EXPECT_TRUE(found) << name << " draws " << plot << ".png, which its result schema does not list";
    }
  }
  EXPECT_GE(listed, 20);
}

class JobViewsApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { daemon_ = new Daemon("--workers 1"); }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon& d() { return *daemon_; }
  static Daemon* daemon_;
};
Daemon* JobViewsApi::daemon_ = nullptr;

TEST_F(JobViewsApi, APlotTheKindDoesNotDrawIsA404NamingTheOnesItDoes) {
  // An explicit ΔF search (target and input arrays, no axis): t = 0.5 x delayed by two samples.
  std::vector<double> x(400), t(400, 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(0.05 * static_cast<double>(k)) * std::exp(-0.004 * static_cast<double>(k));
  for (std::size_t k = 2; k < x.size(); ++k) t[k] = 0.5 * x[k - 2];
  const Json done = d().run_job("deltaf_search", {{"target", t}, {"input", x}, {"sample_time", 1e-3}, {"d", {0, 3}}, {"m", {0, 2}}, {"n", {0, 1}}});
  ASSERT_EQ(done.value("status", ""), "succeeded") << done.dump().substr(0, 1000);
  const std::string job = "/api/v1/jobs/" + std::to_string(done["id"].get<int>());
  for (const auto& name : done["result"]["plots"]) EXPECT_TRUE(is_png(d().get(job + "/plots/" + name.get<std::string>() + ".png"))) << name;

  const auto other = d().get(job + "/plots/basis_fit.png");
  EXPECT_TRUE(is_problem(other, 404)) << (other ? other->body : "");
  ASSERT_TRUE(other);
  EXPECT_NE(other->body.find("deltaf_per_d.png, deltaf_fit.png, bode.png"), std::string::npos) << other->body;
  // bode.png is the kind's, but this job has no axis to draw it against.
  const auto bode = d().get(job + "/plots/bode.png");
  EXPECT_TRUE(is_problem(bode, 404)) << (bode ? bode->body : "");
  ASSERT_TRUE(bode);
  EXPECT_NE(bode->body.find("needs the job's axis"), std::string::npos) << bode->body;
  // The name is the plot's file name: without .png, or with another extension, there is none.
  for (const char* bad : {"deltaf_per_d", "deltaf_per_d.svg", ".png", "DELTAF_PER_D.png"})
    EXPECT_TRUE(is_problem(d().get(job + "/plots/" + bad), 404)) << bad;
}

}  // namespace
}  // namespace fftune::testing
