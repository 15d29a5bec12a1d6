// A short run of the load test (bench/loadtest.py; the full one is ./fftune.sh bench, figures in
// docs/reliability.md "Load"): 4 clients for 12 s uploading, plotting, reading report pages and
// health against the fftuned built here, the job worker saturated in the second half.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

std::string repository_root() { return FFTUNE_SOURCE_DIR; }

TEST(Load, ShortMixedLoadHasNo5xxStoresEveryAnsweredUploadAndJobsDoNotStarveRequests) {
  const std::string python = "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) GTEST_SKIP() << python << " is not installed (Debian package python3)";
  char tmpl[] = "/tmp/fftune-load-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string out = dir + "/summary.json", log = dir + "/loadtest.log";
  const std::string command = python + " " + repository_root() + "/bench/loadtest.py " + FFTUNED_BINARY +
                              " --seconds 12 --clients 4 --max-samples 30000 --job-samples 20000 --json " + out + " > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream printed;
  printed << std::ifstream(log).rdbuf();
  ASSERT_EQ(status, 0) << command << "\n" << printed.str();
  Json summary;
  ASSERT_NO_THROW(summary = Json::parse(std::ifstream(out))) << printed.str();
  std::system(("rm -rf '" + dir + "'").c_str());
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"].dump();
  EXPECT_EQ(summary["stored_trials"].get<int>(), summary["initial_trials"].get<int>() + summary["uploads_2xx"].get<int>());
  EXPECT_GT(summary["uploads_2xx"].get<int>(), 10) << printed.str();
  EXPECT_GE(summary["jobs_finished"].get<int>(), 1) << printed.str();
  // With the job worker busy, health and plots are still answered promptly (generous bounds:
  // a loaded 2-core machine; the daemon computes the job on both cores meanwhile).
  for (const auto& row : summary["rows"]) {
    if (row["half"] != "jobs running") continue;
    if (row["kind"] == "health") {
      EXPECT_LT(row["p99_ms"].get<double>(), 1000.0) << printed.str();
    }
    if (row["kind"] == "plot_png") {
      EXPECT_LT(row["p99_ms"].get<double>(), 3000.0) << printed.str();
    }
  }
}

}  // namespace
}  // namespace fftune::testing
