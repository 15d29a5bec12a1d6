// Trial uploads parsed without a daemon (server/json/trial_json.h): the inputs fuzz_trial_csv
// found (fuzz/trial_csv_fuzz.cc, docs/reliability.md "Fuzzing"), each a 400 naming the signal
// instead of a stored trial with non-finite metrics or signals.
#include "server/json/trial_json.h"

#include <gtest/gtest.h>

#include <cmath>

#include "server/http/problem.h"

namespace fftune::server {
namespace {

class TrialJson : public ::testing::Test {
 protected:
  TrialJson() : model_(make_preset("dai-double-mass")) {
    axis_.id = 1;
    axis_.preset = "dai-double-mass";
    axis_.sample_time_s = model_.sample_time_s;
    axis_.inputs = model_.plant.inputs();
    axis_.outputs = model_.plant.outputs();
    reference_.id = 7;
    reference_.sample_time_s = axis_.sample_time_s;
    reference_.length = 3;
    reference_.channels = 1;
    reference_.signals.push_back({"position", Signal(Eigen::MatrixXd::Zero(3, 1), axis_.sample_time_s)});
  }
  TrialContext context() const { return {axis_, model_, nullptr, limits_}; }
  /// With a stored reference of three samples (?reference_id=): r comes from it.
  TrialContext with_reference() const { return {axis_, model_, &reference_, limits_}; }
  /// The ApiError's field and detail, or "accepted".
  template <typename F>
  static std::string refusal(F&& parse) {
    try {
      parse();
    } catch (const ApiError& e) {
      return std::to_string(e.status()) + " " + e.field() + ": " + e.what();
    }
    return "accepted";
  }

  AxisModel model_;
  storage::AxisRecord axis_;
  storage::ReferenceRecord reference_;
  InputLimits limits_;
};

TEST_F(TrialJson, ErrorMetricsAreFiniteForEveryRepresentableErrorElseTheTrialIsRefusedNamingE) {
  // fuzz_trial_csv's input, with a three-sample reference: e = (0, −7, 1e308) was stored with
  // "rms":null,"two_norm":null (Σ e² overflowed). The metrics now sum without intermediate
  // overflow: two_norm = 1e308 (to rounding), rms = 1e308/√3.
  const storage::NewTrial fuzzed = trial_from_csv("e\r\n0\r\n-7\r\n01e308", with_reference());
  const Json m = Json::parse(fuzzed.metrics_json);
  EXPECT_DOUBLE_EQ(m["two_norm"].get<double>(), 1e308);
  EXPECT_DOUBLE_EQ(m["rms"].get<double>(), 1e308 / std::sqrt(3.0));
  EXPECT_EQ(m["max"].get<double>(), 1e308);
  // Where e² overflows (|e| ≳ 1.3e154) the metrics are still finite …
  EXPECT_EQ(refusal([&] { trial_from_csv("e,y\n2e154,0\n", context()); }), "accepted");
  // … and only a two-norm beyond the largest double (1.5e308·√2) is refused, naming e.
  EXPECT_EQ(refusal([&] { trial_from_csv("e,y\n1.5e308,0\n1.5e308,0\n", context()); }),
            "400 csv.e: is too large for its error metrics (the 2-norm overflows; |e| is up to 1.5e+308)");
}

TEST_F(TrialJson, SignalThatOverflowsWhenCompletedIsRefusedNamingIt) {
  EXPECT_EQ(refusal([&] { trial_from_csv("e,r\n-1e308,1e308\n", context()); }),
            "400 csv.y: overflows when completed as r − e: the values are too large");
  EXPECT_EQ(refusal([&] { trial_from_csv("e,y\n1e308,1e308\n", context()); }),
            "400 csv.r: overflows when completed as y + e: the values are too large");
  const Json body = {{"signals", {{"e", {1e308, 0.0}}, {"y", {1e308, 0.0}}}}};
  EXPECT_EQ(refusal([&] { trial_from_upload_json(body, context()); }),
            "400 signals.r: overflows when completed as y + e: the values are too large");
}

TEST_F(TrialJson, LargeButFiniteTrialIsStoredWithFiniteMetrics) {
  const storage::NewTrial t = trial_from_csv("e,y\n1e100,0\n-1e100,1\n", context());
  const Json metrics = Json::parse(t.metrics_json);
  EXPECT_DOUBLE_EQ(metrics["max"].get<double>(), 1e100);
  EXPECT_DOUBLE_EQ(metrics["rms"].get<double>(), 1e100);
}

}  // namespace
}  // namespace fftune::server
