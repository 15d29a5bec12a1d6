// API tests of the feedforward job kinds across kinds: bad parameters name the field and store
// nothing, whenever they are found; every listed controller plot renders; a controller's
// feedforward refuses other sample times. Each kind's own tests are in tests/server/kinds/.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {
namespace {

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

}  // namespace
}  // namespace fftune::testing
