// What GET /ilc-sessions/{id}/feedforward and the session plots read (stored_session, without
// building the learner) against the learner the trials are learned with (load_session, the
// oracle): the same feedforward bit for bit, the same learned signal and history — for each
// algorithm, before and after learning, with and without a base controller.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/app/ilc_service.h"
#include "storage/repository.h"
#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

const Json kMove = {{"name", "short move"}, {"sample_time", 2e-4}, {"kind", "fourth_order"}, {"distance", 0.01},
                    {"velocity", 0.2},      {"acceleration", 10.0}, {"jerk", 2000.0},     {"snap", 6e6},
                    {"lead_in", 0.005},     {"dwell", 0.02}};

class IlcService : public ::testing::Test {
 protected:
  static Json post(Daemon& d, const std::string& path, const Json& body, int status) {
    const auto r = d.post_json(path, body);
    EXPECT_TRUE(r && r->status == status) << path << ": " << (r ? r->body : "no answer");
    return r ? body_json(r) : Json::object();
  }
};

TEST_F(IlcService, TheStoredFeedforwardIsTheLearnersBitForBit) {
  Daemon d("--workers 1");
  const int axis = post(d, "/api/v1/axes", {{"name", "dai"}, {"preset", "dai-double-mass"}}, 201)["id"];
  const int ref = post(d, "/api/v1/references", kMove, 201)["id"];
  const std::string sessions = "/api/v1/axes/" + std::to_string(axis) + "/ilc-sessions";
  std::vector<int> ids;
  // tc_inversion (the SISO default) before any trial and after three.
  ids.push_back(post(d, sessions, {{"reference_id", ref}}, 201)["id"]);
  ids.push_back(post(d, sessions, {{"reference_id", ref}}, 201)["id"]);
  d.succeeded_job("ilc_run", {{"session_id", ids.back()}, {"iterations", 3}});
  // model inversion with a Gaussian Q.
  ids.push_back(post(d, sessions, {{"reference_id", ref}, {"algorithm", "model_inversion"}, {"q", {{"type", "gaussian"}, {"bandwidth_hz", 400}}}},
                     201)["id"]);
  d.succeeded_job("ilc_run", {{"session_id", ids.back()}, {"iterations", 2}});
  // On a base controller: the base's feedforward plus what is learned.
  const int base = d.succeeded_job("ff_fit", {{"ilc_session_id", ids[1]}})["result"]["controller_id"];
  ids.push_back(post(d, sessions, {{"reference_id", ref}, {"base_controller_id", base}}, 201)["id"]);
  ids.push_back(post(d, sessions, {{"reference_id", ref}, {"base_controller_id", base}}, 201)["id"]);
  d.succeeded_job("ilc_run", {{"session_id", ids.back()}, {"iterations", 2}});
  // NOILC (a lifted solve per trial).
  ids.push_back(d.succeeded_job("noilc", {{"axis_id", axis}, {"reference_id", ref}, {"iterations", 2}})["result"]["session_id"]);

  std::unique_ptr<storage::Repository> repo = storage::open_repository("sqlite:" + d.database_path());
  server::App app{*repo, server::InputLimits{}, "test", {}};
  for (int id : ids) {
    SCOPED_TRACE("session " + std::to_string(id));
    const server::StoredSession stored = server::stored_session(app, id);
    const Signal feedforward = server::issued_feedforward(app, stored);
    const std::vector<IlcIteration> history = server::history_of(stored);
    const server::LoadedSession learner = server::load_session(app, id);
    const Signal oracle = learner.learner->feedforward();
    ASSERT_EQ(feedforward.length(), oracle.length());
    ASSERT_EQ(feedforward.channels(), oracle.channels());
    EXPECT_EQ(feedforward.sample_time_s(), oracle.sample_time_s());
    EXPECT_TRUE((feedforward.samples().array() == oracle.samples().array()).all()) << "the feedforward differs";
    EXPECT_TRUE((stored.learned.samples().array() == learner.learner->learned().samples().array()).all()) << "the learned signal differs";
    ASSERT_EQ(history.size(), learner.learner->history().size());
    for (std::size_t i = 0; i < history.size(); ++i) {
      EXPECT_EQ(history[i].iteration, learner.learner->history()[i].iteration);
      EXPECT_TRUE((history[i].rms.array() == learner.learner->history()[i].rms.array()).all());
    }
    // And what the route answers is that signal.
    const Json got = body_json(d.get("/api/v1/ilc-sessions/" + std::to_string(id) + "/feedforward"));
    ASSERT_EQ(got["u_ff"].size(), static_cast<std::size_t>(oracle.length()));
    EXPECT_DOUBLE_EQ(got["u_ff"][oracle.length() / 2].get<double>(), oracle.samples()(oracle.length() / 2, 0));
  }
  // The base controller shows: at iteration 0 the feedforward is not zero.
  EXPECT_GT(server::issued_feedforward(app, server::stored_session(app, ids[3])).samples().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(server::issued_feedforward(app, server::stored_session(app, ids[0])).samples().cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace fftune::testing
