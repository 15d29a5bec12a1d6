// Repository (every backend): ILC sessions (create, get, list, status) and their iterations and signals.
#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class IlcSessions : public RepositoryTest {
 protected:
  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
    axis_ = repo_->create_axis(make_axis("x")).id;
    reference_ = repo_->create_reference(make_reference("p2p")).id;
  }
  Id axis_ = 0;
  Id reference_ = 0;
};

TEST_P(IlcSessions, CreateReturnsRecordAtIterationZeroWithStamps) {
  const IlcSessionRecord session = repo_->create_ilc_session(make_ilc_session(axis_, reference_));
  EXPECT_GT(session.id, 0);
  EXPECT_EQ(session.axis_id, axis_);
  EXPECT_EQ(session.reference_id, reference_);
  EXPECT_EQ(session.stage, "sim");
  EXPECT_EQ(session.algorithm, "model_inversion");
  EXPECT_EQ(session.status, "waiting_for_trial");
  EXPECT_EQ(session.status_reason, "");
  EXPECT_EQ(session.iteration, 0);
  EXPECT_EQ(session.stamp.created_by, "local");
  EXPECT_FALSE(session.stamp.created_at.empty());
  EXPECT_EQ(session.updated_at, session.stamp.created_at);
}

TEST_P(IlcSessions, GetReturnsWhatWasCreatedAfterReopen) {
  const NewIlcSession input = make_ilc_session(axis_, reference_);
  const IlcSessionRecord created = repo_->create_ilc_session(input);
  reopen();
  const std::optional<IlcSessionRecord> session = repo_->get_ilc_session(created.id);
  ASSERT_TRUE(session);
  EXPECT_EQ(session->axis_id, axis_);
  EXPECT_EQ(session->reference_id, reference_);
  EXPECT_EQ(session->settings_json, input.settings_json);
  EXPECT_EQ(session->status, input.status);
  EXPECT_EQ(session->iteration, 0);
  EXPECT_EQ(session->stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(session->updated_at, created.updated_at);
}

TEST_P(IlcSessions, InitialSignalIsIterationZeroBitExactAfterReopen) {
  const NewIlcSession input = make_ilc_session(axis_, reference_, 500, 3);
  const Id id = repo_->create_ilc_session(input).id;
  reopen();
  const std::optional<Signal> signal = repo_->get_ilc_signal(id, 0);
  ASSERT_TRUE(signal);
  EXPECT_TRUE(bit_exact(input.initial_signal, *signal));
  EXPECT_FALSE(repo_->get_ilc_signal(id, 1));
}

TEST_P(IlcSessions, GetMissingIsNullopt) {
  EXPECT_FALSE(repo_->get_ilc_session(99));
  EXPECT_FALSE(repo_->get_ilc_signal(99, 0));
  EXPECT_TRUE(repo_->list_ilc_iterations(99).empty());
}

TEST_P(IlcSessions, MissingAxisIsAConflictNamingTheIdAndWritesNothing) {
  EXPECT_STORAGE_ERROR(repo_->create_ilc_session(make_ilc_session(4242, reference_)), StorageError::Kind::kConflict,
                       "axis 4242");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("ilc_sessions"), 0);
  EXPECT_EQ(raw.count("ilc_signals"), 0);
}

TEST_P(IlcSessions, MissingReferenceIsAConflictNamingTheIdAndWritesNothing) {
  EXPECT_STORAGE_ERROR(repo_->create_ilc_session(make_ilc_session(axis_, 777)), StorageError::Kind::kConflict,
                       "reference 777");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("ilc_sessions"), 0);
  EXPECT_EQ(raw.count("ilc_signals"), 0);
}

TEST_P(IlcSessions, SetStatusChangesStatusReasonAndUpdatedAt) {
  const IlcSessionRecord created = repo_->create_ilc_session(make_ilc_session(axis_, reference_));
  EXPECT_TRUE(repo_->set_ilc_session_status(created.id, "stopped", "stopped by local"));
  const std::optional<IlcSessionRecord> session = repo_->get_ilc_session(created.id);
  ASSERT_TRUE(session);
  EXPECT_EQ(session->status, "stopped");
  EXPECT_EQ(session->status_reason, "stopped by local");
  EXPECT_GT(session->updated_at, created.updated_at);
  EXPECT_EQ(session->stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(session->iteration, 0);
}

TEST_P(IlcSessions, SetStatusOfMissingSessionIsFalse) {
  EXPECT_FALSE(repo_->set_ilc_session_status(5, "stopped", ""));
}

class IlcSessionLists : public IlcSessions {
 protected:
  void SetUp() override {
    IlcSessions::SetUp();
    if (IsSkipped()) return;
    other_axis_ = repo_->create_axis(make_axis("y")).id;
    // axis_: 3 sessions (the middle one stopped); other_axis_: 1.
    for (int i = 0; i < 3; ++i) ids_.push_back(repo_->create_ilc_session(make_ilc_session(axis_, reference_, 4)).id);
    ids_.push_back(repo_->create_ilc_session(make_ilc_session(other_axis_, reference_, 4)).id);
    repo_->set_ilc_session_status(ids_[1], "stopped", "");
  }
  std::vector<Id> ids_;
  Id other_axis_ = 0;
};

TEST_P(IlcSessionLists, ListsEverythingNewestFirst) {
  const Page<IlcSessionRecord> page = repo_->list_ilc_sessions({});
  EXPECT_EQ(page.total, 4);
  ASSERT_EQ(page.items.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(page.items[i].id, ids_[3 - i]);
}

TEST_P(IlcSessionLists, FiltersByAxisAndStatus) {
  IlcSessionQuery query;
  query.axis_id = axis_;
  EXPECT_EQ(repo_->list_ilc_sessions(query).total, 3);
  query.status = "waiting_for_trial";
  const Page<IlcSessionRecord> page = repo_->list_ilc_sessions(query);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids_[2]);
  EXPECT_EQ(page.items[1].id, ids_[0]);
  query.axis_id.reset();
  query.status = "stopped";
  EXPECT_EQ(repo_->list_ilc_sessions(query).total, 1);
}

TEST_P(IlcSessionLists, PaginatesWithClampedLimitAndOffset) {
  IlcSessionQuery query;
  query.limit = 0;   // → 1
  query.offset = -2; // → 0
  const Page<IlcSessionRecord> first = repo_->list_ilc_sessions(query);
  EXPECT_EQ(first.total, 4);
  ASSERT_EQ(first.items.size(), 1u);
  EXPECT_EQ(first.items[0].id, ids_[3]);
  query.limit = 2;
  query.offset = 3;
  const Page<IlcSessionRecord> last = repo_->list_ilc_sessions(query);
  ASSERT_EQ(last.items.size(), 1u);
  EXPECT_EQ(last.items[0].id, ids_[0]);
}

FFTUNE_ON_EVERY_BACKEND(IlcSessions);
FFTUNE_ON_EVERY_BACKEND(IlcSessionLists);

}  // namespace
}  // namespace fftune::storage::testing
