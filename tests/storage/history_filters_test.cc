// Repository (every backend): the lab-history filters every list shares (user, created-at range) and the
// kind filters of the session lists. Oracle: the records' own stamps, filtered by hand.
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class HistoryFilters : public RepositoryTest {};

template <typename Record>
std::vector<Id> ids(const Page<Record>& page) {
  std::vector<Id> out;
  for (const auto& r : page.items) out.push_back(r.id);
  return out;
}

// Two users create one of each record, alternating; a range of stamps then selects exactly the
// records whose created_at lies inside it, and the user filter those of one user.
TEST_P(HistoryFilters, UserAndDateRangeSelectTheSameRecordsInEveryList) {
  const Id axis = repo_->create_axis(make_axis("x")).id;
  const Id ref = repo_->create_reference(make_reference("r")).id;
  struct Made {
    Id trial, ilc, job, controller, tuning;
  };
  std::vector<Made> made;
  for (int i = 0; i < 4; ++i) {
    const std::string user = i % 2 ? "bob" : "alice";
    NewTrial t = make_trial(axis, ref);
    t.created_by = user;
    NewIlcSession s = make_ilc_session(axis, ref);
    s.created_by = user;
    s.algorithm = i < 2 ? "model_inversion" : "noilc";
    NewJob j = make_job("simulate", axis);
    j.created_by = user;
    NewController c = make_controller(axis);
    c.created_by = user;
    NewTuningSession u = make_tuning_session(axis, i < 2 ? "iv" : "mdi");
    u.created_by = user;
    Made m{repo_->create_trial(t).id, repo_->create_ilc_session(s).id, repo_->create_job(j).id,
           repo_->create_controller(c).id, repo_->create_tuning_session(u).id};
    made.push_back(m);
  }
  // Records 1 and 2: from record 1's first stamp (its trial) up to record 3's first stamp.
  StampFilter range;
  range.created_from = repo_->get_trial(made[1].trial, false)->stamp.created_at;
  range.created_before = repo_->get_trial(made[3].trial, false)->stamp.created_at;
  auto expect_two = [&](auto page, auto member) {
    ASSERT_EQ(page.total, 2);
    EXPECT_EQ(ids(page), (std::vector<Id>{made[2].*member, made[1].*member}));  // newest first
  };
  TrialQuery tq;
  tq.stamp = range;
  expect_two(repo_->list_trials(tq), &Made::trial);
  IlcSessionQuery sq;
  sq.stamp = range;
  expect_two(repo_->list_ilc_sessions(sq), &Made::ilc);
  JobQuery jq;
  jq.stamp = range;
  expect_two(repo_->list_jobs(jq), &Made::job);
  ControllerQuery cq;
  cq.stamp = range;
  expect_two(repo_->list_controllers(cq), &Made::controller);
  TuningSessionQuery uq;
  uq.stamp = range;
  expect_two(repo_->list_tuning_sessions(uq), &Made::tuning);
  // The user filter alone: bob made records 1 and 3.
  JobQuery bob;
  bob.stamp.created_by = "bob";
  EXPECT_EQ(ids(repo_->list_jobs(bob)), (std::vector<Id>{made[3].job, made[1].job}));
  // Both: bob inside the range → record 1 only.
  ControllerQuery both;
  both.stamp = range;
  both.stamp.created_by = "bob";
  EXPECT_EQ(ids(repo_->list_controllers(both)), (std::vector<Id>{made[1].controller}));
  // An empty range (from ≥ before) matches nothing; a user nobody is matches nothing.
  TrialQuery empty;
  empty.stamp.created_from = range.created_before;
  empty.stamp.created_before = range.created_from;
  EXPECT_EQ(repo_->list_trials(empty).total, 0);
  TuningSessionQuery nobody;
  nobody.stamp.created_by = "carol";
  EXPECT_EQ(repo_->list_tuning_sessions(nobody).total, 0);
  // Kind filters of the session lists.
  IlcSessionQuery noilc;
  noilc.algorithm = "noilc";
  EXPECT_EQ(ids(repo_->list_ilc_sessions(noilc)), (std::vector<Id>{made[3].ilc, made[2].ilc}));
  TuningSessionQuery iv;
  iv.method = "iv";
  EXPECT_EQ(ids(repo_->list_tuning_sessions(iv)), (std::vector<Id>{made[1].tuning, made[0].tuning}));
}

FFTUNE_ON_EVERY_BACKEND(HistoryFilters);

}  // namespace
}  // namespace fftune::storage::testing
