// API tests of /health, /presets and /axes against a real fftuned on loopback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "core/lti/conversions.h"
#include "core/lti/delay.h"
#include "core/lti/discretize.h"
#include "core/lti/interconnect.h"
#include "core/lti/polynomial.h"
#include "core/lti/transfer_function.h"
#include "server/json/axis_json.h"
#include "server/json/model_json.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

class AxesApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { daemon_ = new Daemon(); }
  static void TearDownTestSuite() {
    delete daemon_;
    daemon_ = nullptr;
  }
  static Daemon* daemon_;
  const Daemon& d() const { return *daemon_; }

  static Json explicit_axis(const std::string& name) {
    // 1/(m s²) rigid body of 2 kg, continuous with a 0.5 ms delay, and a discrete PD + lowpass.
    return {{"name", name},
            {"sample_time", 1e-3},
            {"plant", {{"type", "tf"}, {"domain", "s"}, {"num", {1.0}}, {"den", {2.0, 0.0, 0.0}}, {"delay_s", 5e-4}}},
            {"feedback", {{"type", "zpk"}, {"zeros", {{0.95, 0.0}}}, {"poles", {{0.5, 0.0}}}, {"gain", 4000.0}}},
            {"structure", "parallel"},
            {"simulator", {{"noise_std", 1e-7}, {"seed", 3}}},
            {"units", {{"input", "N"}, {"output", "m"}}}};
  }
};
Daemon* AxesApi::daemon_ = nullptr;

TEST_F(AxesApi, HealthNamesVersionAndStorage) {
  const auto r = d().get("/api/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const Json j = body_json(r);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["storage"], "sqlite");
  EXPECT_FALSE(j["version"].get<std::string>().empty());
}

TEST_F(AxesApi, PresetsAreListed) {
  const Json j = body_json(d().get("/api/v1/presets"));
  ASSERT_EQ(j["total"], 4);
  EXPECT_EQ(j["items"][0]["name"], "dai-double-mass");
  EXPECT_EQ(j["items"][3]["outputs"], 3);
}

TEST_F(AxesApi, CreateFromPresetGivesModelsAndTheAuthorsLoopFigures) {
  const auto r = d().post_json("/api/v1/axes", {{"name", "x stage"}, {"preset", "dai-double-mass"}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const Json j = body_json(r);
  EXPECT_EQ(j["preset"], "dai-double-mass");
  EXPECT_DOUBLE_EQ(j["sample_time"].get<double>(), 2e-4);
  EXPECT_EQ(j["models"]["feedback"]["type"], "zpk");
  EXPECT_EQ(j["models"]["plant"]["poles"].size(), 6u);
  EXPECT_NEAR(j["loop"]["channels"][0]["crossover_hz"].get<double>(), 176.08, 0.05);
  EXPECT_NEAR(j["loop"]["channels"][0]["phase_margin_deg"].get<double>(), 44.5, 0.1);
  EXPECT_TRUE(j["loop"]["closed_loop_stable"].get<bool>());
  EXPECT_EQ(r->get_header_value("Location"), "/api/v1/axes/" + std::to_string(j["id"].get<int>()));
  const Json again = body_json(d().get("/api/v1/axes/" + std::to_string(j["id"].get<int>())));
  EXPECT_EQ(again["name"], "x stage");
}

TEST_F(AxesApi, CreateFromExplicitModelsInEveryForm) {
  const auto r = d().post_json("/api/v1/axes", explicit_axis("rigid"));
  ASSERT_EQ(r->status, 201) << r->body;
  const Json j = body_json(r);
  EXPECT_EQ(j["inputs"], 1);
  // Padé order 2 of the delay plus the double integrator: 4 states.
  EXPECT_EQ(j["models"]["plant"]["poles"].size(), 4u);
  Json ss = explicit_axis("ss form");
  ss["plant"] = {{"type", "ss"}, {"A", {{1.0, 1e-3}, {0.0, 1.0}}}, {"B", {{2.5e-7}, {5e-4}}}, {"C", {{1.0, 0.0}}}, {"D", {{0.0}}}};
  EXPECT_EQ(d().post_json("/api/v1/axes", ss)->status, 201);
  Json mimo = {{"name", "2x2"},
               {"sample_time", 1e-3},
               {"plant", {{"type", "tf_matrix"},
                          {"entries", {{{{"type", "tf"}, {"num", {0.1}}, {"den", {1.0, -0.9}}}, {{"type", "tf"}, {"num", {0.02}}, {"den", {1.0, -0.9}}}},
                                       {{{"type", "tf"}, {"num", {0.01}}, {"den", {1.0, -0.8}}}, {{"type", "tf"}, {"num", {0.1}}, {"den", {1.0, -0.8}}}}}}}},
               {"feedback", {{"type", "ss"}, {"A", Json::array()}, {"B", Json::array()}, {"C", Json::array()}, {"D", {{1.0, 0.0}, {0.0, 1.0}}}}}};
  const auto m = d().post_json("/api/v1/axes", mimo);
  ASSERT_EQ(m->status, 201) << m->body;
  EXPECT_EQ(body_json(m)["outputs"], 2);
  // Entry-wise realization has 4 states; the shared column poles make the minimal one 2.
  EXPECT_EQ(body_json(m)["models"]["plant"]["A"].size(), 2u);
}

TEST_F(AxesApi, ListIsPaginatedNewestFirst) {
  for (int i = 0; i < 3; ++i) d().post_json("/api/v1/axes", {{"name", "page " + std::to_string(i)}, {"preset", "feng-piezo"}});
  const Json all = body_json(d().get("/api/v1/axes?preset=feng-piezo"));
  ASSERT_GE(all["total"].get<int>(), 3);
  const Json page = body_json(d().get("/api/v1/axes?preset=feng-piezo&limit=2&offset=1"));
  ASSERT_EQ(page["items"].size(), 2u);
  EXPECT_EQ(page["items"][0]["id"], all["items"][1]["id"]);
  EXPECT_GT(all["items"][0]["id"].get<int>(), all["items"][1]["id"].get<int>());
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes?limit=0"), 400, "limit"));
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes?offset=-3"), 400, "offset"));
}

TEST_F(AxesApi, PatchRenamesAndChangesTheSimulatorButRejectsBadValues) {
  const Json a = body_json(d().post_json("/api/v1/axes", explicit_axis("patch me")));
  const std::string path = "/api/v1/axes/" + std::to_string(a["id"].get<int>());
  const auto r = d().patch_json(path, {{"name", "renamed"}, {"simulator", {{"noise_std", 0.0}}}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body_json(r)["name"], "renamed");
  EXPECT_EQ(body_json(r)["simulator"]["noise_std"][0], 0.0);
  // An invalid change is refused and nothing changes.
  EXPECT_TRUE(is_problem(d().patch_json(path, {{"plant", {{"type", "tf"}, {"num", {1.0}}, {"den", {0.0, 1.0}}}}}), 400, "plant.den"));
  EXPECT_EQ(body_json(d().get(path))["definition"]["plant"]["den"][0], 2.0);
}

/// A realization as the API's "ss" model.
Json ss_json(const StateSpace& sys) {
  using server::matrix_to_json;
  return {{"type", "ss"}, {"A", matrix_to_json(sys.A())}, {"B", matrix_to_json(sys.B())}, {"C", matrix_to_json(sys.C())}, {"D", matrix_to_json(sys.D())}};
}

// fuzz_model_json's finding 5 (docs/reliability.md): a badly scaled tf (poles 31 000.5 and
// 2.3·10⁻⁵, the zero −0.5) behind a 7-sample delay. It was refused with a 422 while its delay went
// through the eigen- and zero solves; the delay is now kept as structure (core/lti/delay.h), so
// the plant is shown: 7 poles at exactly 0, the zero, the gain.
// A PATCH of the preset once left the record's preset and sample time as they were (the filter
// wrong, simulate failing), and one to a 3 × 3 preset broke the axis's lab sessions.
TEST_F(AxesApi, PatchOfPresetOrSampleTimeKeepsTheRecordInStepAndIsRefusedOnceThereIsHistory) {
  const int axis = body_json(d().post_json("/api/v1/axes", {{"name", "switching"}, {"preset", "dai-double-mass"}}))["id"];
  const std::string path = "/api/v1/axes/" + std::to_string(axis);
  // No history yet: the preset changes, and the record with it.
  const auto patched = d().patch_json(path, {{"preset", "feng-piezo"}});
  ASSERT_EQ(patched->status, 200) << patched->body;
  const Json a = body_json(d().get(path));
  EXPECT_EQ(a["preset"], "feng-piezo");
  EXPECT_DOUBLE_EQ(a["sample_time"].get<double>(), 1e-4);
  const int ref = body_json(d().post_json("/api/v1/references", {{"name", "tri"}, {"sample_time", 1e-4}, {"kind", "triangle"}, {"period", 0.1},
                                                                 {"amplitude", 1e-6}}))["id"];
  ASSERT_EQ(d().post_json(path + "/simulate", {{"reference_id", ref}})->status, 201);  // it simulates at its new sample time
  // Now it has a trial: preset, sample time and dimensions are fixed; the name and the simulator are not.
  const std::string before = d().get(path)->body;
  for (const Json& change : {Json{{"preset", "bristow-pkm"}}, Json{{"preset", "dai-double-mass"}}}) {
    const auto refused = d().patch_json(path, change);
    ASSERT_TRUE(is_problem(refused, 409)) << change.dump();
    EXPECT_NE(body_json(refused)["detail"].get<std::string>().find("has trials"), std::string::npos) << refused->body;
  }
  EXPECT_EQ(d().get(path)->body, before);
  EXPECT_EQ(d().patch_json(path, {{"name", "switching, renamed"}})->status, 200);
  const int explicit_id = body_json(d().post_json("/api/v1/axes", explicit_axis("explicit with history")))["id"];
  const std::string explicit_path = "/api/v1/axes/" + std::to_string(explicit_id);
  const int ref3 = body_json(d().post_json("/api/v1/references", {{"name", "tri3"}, {"sample_time", 1e-3}, {"kind", "triangle"}, {"period", 1.0},
                                                                  {"amplitude", 1e-6}}))["id"];
  ASSERT_EQ(d().post_json(explicit_path + "/simulate", {{"reference_id", ref3}})->status, 201);
  EXPECT_TRUE(is_problem(d().patch_json(explicit_path, {{"sample_time", 2e-3}}), 409));
  EXPECT_DOUBLE_EQ(body_json(d().get(explicit_path))["sample_time"].get<double>(), 1e-3);
}

TEST_F(AxesApi, ADelayedBadlyScaledPlantIsShownWithItsDelayPolesAtTheOrigin) {
  Json body = explicit_axis("delayed, badly scaled");
  body["sample_time"] = 2e-4;
  body["plant"] = {{"type", "tf"}, {"num", {0.1, 0.05}}, {"den", {1.0, -31000.5, 0.7}}, {"delay_samples", 7}};
  const auto created = d().post_json("/api/v1/axes", body);
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  const Json shown = body_json(created)["models"]["plant"];
  int at_origin = 0;
  for (const auto& p : shown["poles"]) at_origin += (p[0] == 0.0 && p[1] == 0.0) ? 1 : 0;
  EXPECT_EQ(at_origin, 7) << shown.dump();
  ASSERT_EQ(shown["zeros"].size(), 1u);
  EXPECT_NEAR(shown["zeros"][0][0].get<double>(), -0.5, 1e-9);
  EXPECT_NEAR(shown["gain"].get<double>(), 0.1, 1e-12);
}

// The same plant with its delay mixed into the dynamics (an orthogonal change of coordinates of
// the whole realization, sent as "ss"): no state is a pure shift any more, its Markov parameters
// are residues against the growth of A^k B, and the factored form does not reproduce its
// frequency response. The zpk form is for display (issue 18): the axis is stored, its models
// carry factored_form.verified = false with the error, the page says the form is approximate,
// and what the loop cannot do is refused for a structural reason in a control engineer's words
// (its closed loop has a pole at z ≈ 31000), never for the display form.
TEST_F(AxesApi, AModelThatCannotBeShownIsStoredAndShownAsApproximate) {
  const TimeBase tb = TimeBase::discrete(2e-4);
  const StateSpace tf = to_state_space(TransferFunction::discrete(Eigen::Vector2d(0.1, 0.05), Eigen::Vector3d(1.0, -31000.5, 0.7), 2e-4));
  const StateSpace G = series(delay_chain(7, 1, tb), tf);
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(G.states(), 1.0, 2.0).normalized();
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(G.states(), G.states()) - 2.0 * v * v.transpose();
  const Json plant = ss_json(StateSpace(H * G.A() * H, H * G.B(), G.C() * H, G.D(), tb));
  Json body = explicit_axis("unshowable");
  body["sample_time"] = 2e-4;
  body["plant"] = plant;
  const auto created = d().post_json("/api/v1/axes", body);
  ASSERT_TRUE(created);
  ASSERT_EQ(created->status, 201) << created->body;
  Json axis = body_json(created);
  const Json& shown = axis["models"]["plant"]["factored_form"];
  EXPECT_FALSE(shown["verified"].get<bool>());
  EXPECT_GT(shown["relative_error"].get<double>(), 1e-6);
  EXPECT_TRUE(axis["models"]["feedback"]["factored_form"]["verified"].get<bool>());
  const std::string path = "/api/v1/axes/" + std::to_string(axis["id"].get<int>());
  const auto page = d().get("/reports/axes/" + std::to_string(axis["id"].get<int>()));
  ASSERT_TRUE(page && page->status == 200);
  EXPECT_NE(page->body.find("approximate"), std::string::npos);
  const Json ref = body_json(d().post_json("/api/v1/references", {{"name", "r"}, {"sample_time", 2e-4}, {"kind", "triangle"}, {"period", 0.02}, {"amplitude", 1e-3}}));
  const auto session = d().post_json(path + "/ilc-sessions", {{"reference_id", ref["id"]}});
  ASSERT_TRUE(session);
  EXPECT_TRUE(is_problem(session, 422, "plant")) << session->body;
  EXPECT_NE(session->body.find("pole at z"), std::string::npos) << session->body;
  EXPECT_EQ(session->body.find("badly scaled"), std::string::npos) << session->body;
  // A merge patch: the "ss" plant replaces the continuous tf; its fields are cleared.
  const Json a = body_json(d().post_json("/api/v1/axes", explicit_axis("patched unshowable")));
  const std::string other = "/api/v1/axes/" + std::to_string(a["id"].get<int>());
  // The stored plant carries its discretization ("zoh", written in at creation): a patch to a
  // discrete model that leaves it is refused naming it, one that clears it too is taken.
  Json plant_patch = plant;
  for (const char* key : {"num", "den", "domain", "delay_s"}) plant_patch[key] = nullptr;
  EXPECT_TRUE(is_problem(d().patch_json(other, {{"plant", plant_patch}, {"sample_time", 2e-4}}), 400, "plant.discretization"));
  plant_patch["discretization"] = nullptr;
  const auto patched = d().patch_json(other, {{"plant", plant_patch}, {"sample_time", 2e-4}});
  ASSERT_TRUE(patched);
  EXPECT_EQ(patched->status, 200) << patched->body.substr(0, 400);
  EXPECT_EQ(body_json(d().get(other))["definition"]["plant"]["type"], "ss");
}

// Issue 18 item 5: a controller entered in s is discretized by the method the user names —
// Tustin by default for a controller, ZOH for the plant — and the definition and the page say
// which. Each discrete response is checked against core's discretization of the same continuous
// model (a PI + lead: kp (s + ki)/s · (s + a)/(s + b)), the prewarped one against the continuous
// response itself at the prewarp frequency, the matched one by its poles e^{pT}.
TEST_F(AxesApi, AControllerEnteredInSIsDiscretizedByTheNamedMethod) {
  const double T = 1e-3, kp = 2000.0, ki = 2 * std::numbers::pi * 5, a = 2 * std::numbers::pi * 10, b = 2 * std::numbers::pi * 100;
  const Eigen::VectorXd num = poly_multiply(Eigen::Vector2d(kp, kp * ki), Eigen::Vector2d(1.0, a));
  const Eigen::VectorXd den = poly_multiply(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(1.0, b));
  const StateSpace continuous = to_state_space(TransferFunction::continuous(num, den));
  auto axis_with = [&](const std::string& name, Json extra) {
    Json body = explicit_axis(name);
    Json fb = {{"type", "tf"}, {"domain", "s"}, {"num", std::vector<double>(num.data(), num.data() + num.size())},
               {"den", std::vector<double>(den.data(), den.data() + den.size())}};
    fb.update(extra);
    body["feedback"] = fb;
    return d().post_json("/api/v1/axes", body);
  };
  // The displayed feedback's transfer function at a point of the unit circle.
  auto response = [&](const Json& axis, double f) {
    const Json& tf = axis["models"]["feedback"]["tf"];
    const std::complex<double> z = std::polar(1.0, 2 * std::numbers::pi * f * T);
    std::complex<double> n = 0, dd = 0;
    for (const auto& c : tf["num"]) n = n * z + c.get<double>();
    for (const auto& c : tf["den"]) dd = dd * z + c.get<double>();
    return n / dd;
  };
  const Eigen::VectorXd probe = Eigen::VectorXd::Constant(1, 40.0);
  const auto by_default = axis_with("s controller", Json::object());
  ASSERT_TRUE(by_default && by_default->status == 201) << (by_default ? by_default->body : "");
  const Json def_axis = body_json(by_default);
  EXPECT_EQ(def_axis["definition"]["feedback"]["discretization"], "tustin");
  EXPECT_EQ(def_axis["definition"]["plant"]["discretization"], "zoh");
  const std::complex<double> tustin = discretize_tustin(continuous, T).frequency_response_siso(probe)(0);
  EXPECT_LT(std::abs(response(def_axis, 40.0) - tustin), 1e-9 * std::abs(tustin));
  const std::complex<double> zoh = discretize_zoh(continuous, T).frequency_response_siso(probe)(0);
  EXPECT_GT(std::abs(tustin - zoh), 1e-3 * std::abs(tustin));  // the methods differ here
  const auto page = d().get("/reports/axes/" + std::to_string(def_axis["id"].get<int>()));
  ASSERT_TRUE(page && page->status == 200);
  EXPECT_NE(page->body.find("tustin (entered in s)"), std::string::npos);
  // zoh by name
  const Json z = body_json(axis_with("s controller zoh", {{"discretization", "zoh"}}));
  EXPECT_LT(std::abs(response(z, 40.0) - zoh), 1e-9 * std::abs(zoh));
  // tustin prewarped at 100 Hz: exact there
  const Json w = body_json(axis_with("s controller prewarp", {{"discretization", "tustin"}, {"prewarp_hz", 100.0}}));
  const std::complex<double> exact = continuous.frequency_response_siso(Eigen::VectorXd::Constant(1, 100.0))(0);
  EXPECT_LT(std::abs(response(w, 100.0) - exact), 1e-9 * std::abs(exact));
  // matched: poles at e^{pT} (z = 1 and e^{-bT})
  const Json m = body_json(axis_with("s controller matched", {{"discretization", "matched"}}));
  std::vector<double> poles;
  for (const auto& p : m["models"]["feedback"]["poles"]) poles.push_back(p[0].get<double>());
  std::sort(poles.begin(), poles.end());
  ASSERT_EQ(poles.size(), 2u);
  EXPECT_NEAR(poles[0], std::exp(-b * T), 1e-9);
  EXPECT_NEAR(poles[1], 1.0, 1e-9);
  // Bad input names the field and stores nothing.
  const std::int64_t before = body_json(d().get("/api/v1/axes"))["total"];
  EXPECT_TRUE(is_problem(axis_with("bad", {{"discretization", "euler"}}), 400, "feedback.discretization"));
  EXPECT_TRUE(is_problem(axis_with("bad", {{"discretization", "zoh"}, {"prewarp_hz", 50.0}}), 400, "feedback.prewarp_hz"));
  EXPECT_TRUE(is_problem(axis_with("bad", {{"discretization", "tustin"}, {"prewarp_hz", 600.0}}), 400, "feedback.prewarp_hz"));
  EXPECT_TRUE(is_problem(axis_with("bad", {{"pole_count", 2}}), 400, "feedback.pole_count"));
  Json discrete = explicit_axis("bad");
  discrete["feedback"]["discretization"] = "tustin";
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", discrete), 400, "feedback.discretization"));
  EXPECT_EQ(body_json(d().get("/api/v1/axes"))["total"], before);
  // A stored definition without the field is what it always was: ZOH.
  Json legacy = explicit_axis("legacy");
  legacy.erase("name");
  legacy["feedback"] = {{"type", "tf"}, {"domain", "s"}, {"num", std::vector<double>(num.data(), num.data() + num.size())},
                        {"den", std::vector<double>(den.data(), den.data() + den.size())}};
  const AxisModel old = server::axis_model_from_definition("legacy", legacy, server::InputLimits{});
  EXPECT_LT(std::abs(old.feedback.frequency_response_siso(probe)(0) - zoh), 1e-9 * std::abs(zoh));
}

TEST_F(AxesApi, DeleteRefusesWithTrialsUnlessCascade) {
  const Json a = body_json(d().post_json("/api/v1/axes", {{"name", "delete me"}, {"preset", "boeren-two-mass"}}));
  const std::string path = "/api/v1/axes/" + std::to_string(a["id"].get<int>());
  const Json ref = body_json(d().post_json("/api/v1/references", {{"name", "r"}, {"sample_time", 1e-3}, {"kind", "triangle"}, {"period", 1.0}, {"amplitude", 1.0}}));
  ASSERT_EQ(d().post_json(path + "/simulate", {{"reference_id", ref["id"]}})->status, 201);
  EXPECT_TRUE(is_problem(d().del(path), 409));
  EXPECT_EQ(d().get(path)->status, 200);
  EXPECT_EQ(d().del(path + "?cascade=true")->status, 204);
  EXPECT_TRUE(is_problem(d().get(path), 404));
  EXPECT_TRUE(is_problem(d().del(path), 404));
}

TEST_F(AxesApi, BadAxisBodiesNameTheField) {
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", {{"name", "u"}, {"preset", "no-such"}}), 400, "preset"));
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", {{"preset", "feng-piezo"}}), 400, "name"));
  EXPECT_TRUE(is_problem(d().post("/api/v1/axes", "{\"name\": ", "application/json"), 400));
  EXPECT_TRUE(is_problem(d().post("/api/v1/axes", "{\"name\":\"x\",\"sample_time\":1e400}", "application/json"), 400));
  EXPECT_TRUE(is_problem(d().post("/api/v1/axes", "[1,2]", "application/json"), 400));
  Json a = explicit_axis("bad");
  a["sample_time"] = -1e-3;
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "sample_time"));
  a = explicit_axis("bad");
  a["plant"]["den"] = {0.0, 1.0};
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "plant.den"));
  a = explicit_axis("bad");
  a["plant"]["type"] = "bode";
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "plant.type"));
  a = explicit_axis("bad");
  a["feedback"] = {{"type", "ss"}, {"A", Json::array()}, {"B", Json::array()}, {"C", Json::array()}, {"D", {{1.0, 1.0}}}};
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "feedback"));
  a = explicit_axis("bad");
  a["feedback"]["poles"] = {{0.5, 0.1}};  // complex pole without its conjugate
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "feedback.poles"));
  a = explicit_axis("bad");
  a["plant"]["delay_s"] = "soon";
  EXPECT_TRUE(is_problem(d().post_json("/api/v1/axes", a), 400, "plant.delay_s"));
  // Nothing of the above was stored.
  EXPECT_EQ(body_json(d().get("/api/v1/axes?name=bad"))["total"], 0);
}

TEST_F(AxesApi, UnknownIdsPathsAndMethods) {
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes/999999"), 404));
  EXPECT_TRUE(is_problem(d().get("/api/v1/axes/abc"), 404));
  EXPECT_TRUE(is_problem(d().get("/api/v1/nothing"), 404));
  const auto r = d().del("/api/v1/presets");
  EXPECT_TRUE(is_problem(r, 405));
  EXPECT_EQ(r->get_header_value("Allow"), "GET");
}

}  // namespace
}  // namespace fftune::testing
