// The noilc job: norm-optimal ILC within the amplifier's range.
// Against a real fftuned on loopback (FfApiTest, tests/server/kinds/ff_kinds_fixture.h: one daemon
// and one pipeline run per process).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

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

}  // namespace
}  // namespace fftune::testing
