// Repository (every backend): trials (create, get, list, foreign keys).
#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Trials : public RepositoryTest {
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

TEST_P(Trials, CreateThenGetReturnsTheSameMetadata) {
  NewTrial input = make_trial(axis_, reference_, "lab");
  input.applied_json = R"({"ilc_session_id":3,"iteration":7})";
  const TrialRecord created = repo_->create_trial(input);
  const std::optional<TrialRecord> trial = repo_->get_trial(created.id, false);
  ASSERT_TRUE(trial);
  EXPECT_EQ(trial->axis_id, axis_);
  EXPECT_EQ(trial->reference_id, reference_);
  EXPECT_EQ(trial->source, "lab");
  EXPECT_EQ(trial->applied_json, input.applied_json);
  EXPECT_EQ(trial->metrics_json, input.metrics_json);
  EXPECT_EQ(trial->sample_time_s, input.sample_time_s);
  EXPECT_EQ(trial->length, 32);
  EXPECT_EQ(trial->stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(trial->stamp.created_by, "local");
  EXPECT_TRUE(trial->signals.empty());
}

TEST_P(Trials, ReferenceIdIsOptional) {
  const Id id = repo_->create_trial(make_trial(axis_, std::nullopt)).id;
  const std::optional<TrialRecord> trial = repo_->get_trial(id, false);
  ASSERT_TRUE(trial);
  EXPECT_FALSE(trial->reference_id);
}

TEST_P(Trials, GetMissingIsNullopt) { EXPECT_FALSE(repo_->get_trial(99, true)); }

TEST_P(Trials, SignalsWithDifferentChannelCountsReadBackBitExactAfterReopen) {
  NewTrial input = make_trial(axis_, reference_, "sim", 1000);
  input.signals.clear();
  input.signals.push_back({"r", random_signal(1000, 3, 101)});
  input.signals.push_back({"y", random_signal(1000, 3, 102)});
  input.signals.push_back({"e", random_signal(1000, 3, 103)});
  input.signals.push_back({"u_ff", random_signal(1000, 1, 104, 1e-3)});
  input.signals.push_back({"u_fb", random_signal(1000, 2, 105)});
  const Id id = repo_->create_trial(input).id;
  reopen();
  const std::optional<TrialRecord> trial = repo_->get_trial(id, true);
  ASSERT_TRUE(trial);
  ASSERT_EQ(trial->signals.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(trial->signals[i].name, input.signals[i].name);
    EXPECT_TRUE(bit_exact(input.signals[i].signal, trial->signals[i].signal)) << input.signals[i].name;
  }
}

TEST_P(Trials, LargeFourChannelTrialRoundTripsBitExact) {
  NewTrial input = make_trial(axis_, reference_, "sim", 100000);
  input.signals = {{"e", random_signal(100000, 4, 7)}};
  const Id id = repo_->create_trial(input).id;
  reopen();
  const std::optional<TrialRecord> trial = repo_->get_trial(id, true);
  ASSERT_TRUE(trial);
  ASSERT_EQ(trial->signals.size(), 1u);
  EXPECT_TRUE(bit_exact(input.signals[0].signal, trial->signals[0].signal));
}

TEST_P(Trials, EmptySignalsRoundTrip) {
  NewTrial input = make_trial(axis_, reference_, "sim", 0);
  const Id id = repo_->create_trial(input).id;
  const std::optional<TrialRecord> trial = repo_->get_trial(id, true);
  ASSERT_TRUE(trial);
  ASSERT_EQ(trial->signals.size(), 2u);
  EXPECT_EQ(trial->signals[1].signal.length(), 0);
  EXPECT_EQ(trial->signals[1].signal.channels(), 2);
}

TEST_P(Trials, MissingAxisIsAConflictNamingTheIdAndWritesNothing) {
  RawAccess& raw = database();
  const std::int64_t trials = raw.count("trials");
  const std::int64_t signals = raw.count("trial_signals");
  EXPECT_STORAGE_ERROR(repo_->create_trial(make_trial(4242, reference_)), StorageError::Kind::kConflict, "axis 4242");
  EXPECT_EQ(raw.count("trials"), trials);
  EXPECT_EQ(raw.count("trial_signals"), signals);
  EXPECT_EQ(raw.last_id("trials"), "");  // no id was even taken
}

TEST_P(Trials, MissingReferenceIsAConflictNamingTheIdAndWritesNothing) {
  EXPECT_STORAGE_ERROR(repo_->create_trial(make_trial(axis_, 777)), StorageError::Kind::kConflict, "reference 777");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trials"), 0);
  EXPECT_EQ(raw.count("trial_signals"), 0);
}

TEST_P(Trials, SignalLengthDifferentFromTrialLengthIsRejected) {
  NewTrial input = make_trial(axis_, reference_);
  input.signals.push_back({"y", random_signal(31, 1, 3)});
  try {
    repo_->create_trial(input);
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "signals.y");
  }
  EXPECT_EQ(repo_->list_trials({}).total, 0);
}

TEST_P(Trials, FailedSignalInsertRollsBackTheTrialRow) {
  // A trigger makes the second signal's INSERT fail after the trial row and the first signal are in.
  database().refuse("trial_signals", "INSERT", "NEW.name = 'u_ff'");
  EXPECT_STORAGE_ERROR(repo_->create_trial(make_trial(axis_, reference_)), StorageError::Kind::kConflict,
                       "refused by test");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trials"), 0);
  EXPECT_EQ(raw.count("trial_signals"), 0);
}

class TrialLists : public Trials {
 protected:
  void SetUp() override {
    Trials::SetUp();
    if (IsSkipped()) return;
    other_axis_ = repo_->create_axis(make_axis("y")).id;
    other_reference_ = repo_->create_reference(make_reference("tri", "triangle")).id;
    // axis_: 3 sim on reference_, 2 lab on other_reference_; other_axis_: 1 sim on reference_.
    for (int i = 0; i < 3; ++i) ids_.push_back(repo_->create_trial(make_trial(axis_, reference_, "sim", 4)).id);
    for (int i = 0; i < 2; ++i) ids_.push_back(repo_->create_trial(make_trial(axis_, other_reference_, "lab", 4)).id);
    ids_.push_back(repo_->create_trial(make_trial(other_axis_, reference_, "sim", 4)).id);
  }
  std::vector<Id> ids_;
  Id other_axis_ = 0;
  Id other_reference_ = 0;
};

TEST_P(TrialLists, ListsEverythingNewestFirstWithoutSignals) {
  const Page<TrialRecord> page = repo_->list_trials({});
  EXPECT_EQ(page.total, 6);
  ASSERT_EQ(page.items.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(page.items[i].id, ids_[5 - i]);
    EXPECT_TRUE(page.items[i].signals.empty());
  }
}

TEST_P(TrialLists, FiltersByAxis) {
  TrialQuery query;
  query.axis_id = axis_;
  EXPECT_EQ(repo_->list_trials(query).total, 5);
  query.axis_id = other_axis_;
  const Page<TrialRecord> page = repo_->list_trials(query);
  EXPECT_EQ(page.total, 1);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, ids_[5]);
}

TEST_P(TrialLists, FiltersByReference) {
  TrialQuery query;
  query.reference_id = reference_;
  EXPECT_EQ(repo_->list_trials(query).total, 4);
}

TEST_P(TrialLists, FiltersBySource) {
  TrialQuery query;
  query.source = "lab";
  const Page<TrialRecord> page = repo_->list_trials(query);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids_[4]);
  EXPECT_EQ(page.items[1].id, ids_[3]);
}

TEST_P(TrialLists, CombinesFiltersWithAnd) {
  TrialQuery query;
  query.axis_id = axis_;
  query.reference_id = reference_;
  query.source = "sim";
  EXPECT_EQ(repo_->list_trials(query).total, 3);
  query.source = "lab";
  EXPECT_EQ(repo_->list_trials(query).total, 0);
}

TEST_P(TrialLists, PaginatesAFilteredListWithItsOwnTotal) {
  TrialQuery query;
  query.axis_id = axis_;
  query.limit = 2;
  query.offset = 1;
  const Page<TrialRecord> page = repo_->list_trials(query);
  EXPECT_EQ(page.total, 5);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids_[3]);
  EXPECT_EQ(page.items[1].id, ids_[2]);
}

FFTUNE_ON_EVERY_BACKEND(Trials);
FFTUNE_ON_EVERY_BACKEND(TrialLists);

}  // namespace
}  // namespace fftune::storage::testing
