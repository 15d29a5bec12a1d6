// SqliteRepository::record_ilc_step: one learning step is one transaction.
#include <thread>

#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class IlcSteps : public RepositoryTest {
 protected:
  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
    axis_ = repo_->create_axis(make_axis("x")).id;
    reference_ = repo_->create_reference(make_reference("p2p")).id;
    session_ = repo_->create_ilc_session(make_ilc_session(axis_, reference_)).id;
  }

  /// Row counts of every table a step writes, and the trials id sequence.
  struct Counts {
    std::int64_t trials, trial_signals, iterations, signals;
    std::string trial_sequence, session;
    bool operator==(const Counts&) const = default;
  };
  Counts counts() {
    RawAccess& raw = database();
    return Counts{raw.count("trials"),
                  raw.count("trial_signals"),
                  raw.count("ilc_iterations"),
                  raw.count("ilc_signals"),
                  raw.last_id("trials"),
                  raw.text("SELECT iteration || ' ' || status || ' ' || status_reason || ' ' || updated_at "
                           "FROM ilc_sessions WHERE id = " + std::to_string(session_))};
  }

  Id axis_ = 0;
  Id reference_ = 0;
  Id session_ = 0;
};

TEST_P(IlcSteps, StoresTheTrialWithItsSignals) {
  const IlcStep step = make_ilc_step(axis_, reference_, 0);
  const Id trial_id = repo_->record_ilc_step(session_, step);
  const std::optional<TrialRecord> trial = repo_->get_trial(trial_id, true);
  ASSERT_TRUE(trial);
  EXPECT_EQ(trial->axis_id, axis_);
  EXPECT_EQ(trial->reference_id, reference_);
  EXPECT_EQ(trial->applied_json, step.trial.applied_json);
  EXPECT_EQ(trial->length, step.trial.length);
  ASSERT_EQ(trial->signals.size(), step.trial.signals.size());
  for (std::size_t i = 0; i < trial->signals.size(); ++i) {
    EXPECT_EQ(trial->signals[i].name, step.trial.signals[i].name);
    EXPECT_TRUE(bit_exact(step.trial.signals[i].signal, trial->signals[i].signal));
  }
}

TEST_P(IlcSteps, StoresTheIterationRow) {
  const IlcStep step = make_ilc_step(axis_, reference_, 0);
  const Id trial_id = repo_->record_ilc_step(session_, step);
  const std::vector<IlcIterationRecord> iterations = repo_->list_ilc_iterations(session_);
  ASSERT_EQ(iterations.size(), 1u);
  EXPECT_EQ(iterations[0].iteration, 0);
  EXPECT_EQ(iterations[0].trial_id, trial_id);
  EXPECT_EQ(iterations[0].metrics_json, step.metrics_json);
  EXPECT_EQ(iterations[0].created_at, repo_->get_trial(trial_id, false)->stamp.created_at);
}

TEST_P(IlcSteps, StoresTheNextSignalAsTheFollowingIteration) {
  const IlcStep step = make_ilc_step(axis_, reference_, 0);
  repo_->record_ilc_step(session_, step);
  const std::optional<Signal> next = repo_->get_ilc_signal(session_, 1);
  ASSERT_TRUE(next);
  EXPECT_TRUE(bit_exact(*step.next_signal, *next));
  EXPECT_FALSE(repo_->get_ilc_signal(session_, 2));
}

TEST_P(IlcSteps, AdvancesTheSessionAndSetsItsStatus) {
  const IlcSessionRecord before = *repo_->get_ilc_session(session_);
  IlcStep step = make_ilc_step(axis_, reference_, 0);
  step.status = "converged";
  step.status_reason = "rms below 1e-6";
  repo_->record_ilc_step(session_, step);
  const std::optional<IlcSessionRecord> after = repo_->get_ilc_session(session_);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->iteration, 1);
  EXPECT_EQ(after->status, "converged");
  EXPECT_EQ(after->status_reason, "rms below 1e-6");
  EXPECT_GT(after->updated_at, before.updated_at);
  EXPECT_EQ(after->stamp.created_at, before.stamp.created_at);
}

TEST_P(IlcSteps, StepWithoutNextSignalStoresNoSignal) {
  IlcStep step = make_ilc_step(axis_, reference_, 0);
  step.next_signal.reset();
  step.status = "diverged";
  repo_->record_ilc_step(session_, step);
  EXPECT_FALSE(repo_->get_ilc_signal(session_, 1));
  EXPECT_EQ(repo_->get_ilc_session(session_)->iteration, 1);
  EXPECT_EQ(repo_->list_ilc_iterations(session_).size(), 1u);
}

TEST_P(IlcSteps, IterationsAccumulateInAscendingOrderAndSignalsSurviveReopen) {
  std::vector<IlcStep> steps;
  std::vector<Id> trials;
  for (int j = 0; j < 4; ++j) {
    steps.push_back(make_ilc_step(axis_, reference_, j, 200, 2));
    trials.push_back(repo_->record_ilc_step(session_, steps.back()));
  }
  reopen();
  const std::vector<IlcIterationRecord> iterations = repo_->list_ilc_iterations(session_);
  ASSERT_EQ(iterations.size(), 4u);
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(iterations[static_cast<std::size_t>(j)].iteration, j);
    EXPECT_EQ(iterations[static_cast<std::size_t>(j)].trial_id, trials[static_cast<std::size_t>(j)]);
    const std::optional<Signal> signal = repo_->get_ilc_signal(session_, j + 1);
    ASSERT_TRUE(signal) << j + 1;
    EXPECT_TRUE(bit_exact(*steps[static_cast<std::size_t>(j)].next_signal, *signal)) << j + 1;
  }
  EXPECT_EQ(repo_->get_ilc_session(session_)->iteration, 4);
}

TEST_P(IlcSteps, StaleExpectedIterationIsAConflictAndWritesNothing) {
  repo_->record_ilc_step(session_, make_ilc_step(axis_, reference_, 0));
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_ilc_step(session_, make_ilc_step(axis_, reference_, 0)),
                       StorageError::Kind::kConflict,
                       "ILC session " + std::to_string(session_) + " is at iteration 1, not 0");
  EXPECT_EQ(counts(), before);
}

TEST_P(IlcSteps, MissingSessionIsAConflictAndWritesNothing) {
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_ilc_step(999, make_ilc_step(axis_, reference_, 0)),
                       StorageError::Kind::kConflict, "ILC session 999 does not exist");
  EXPECT_EQ(counts(), before);
}

TEST_P(IlcSteps, TrialWithMissingReferenceIsAConflictAndWritesNothing) {
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_ilc_step(session_, make_ilc_step(axis_, 555, 0)), StorageError::Kind::kConflict,
                       "reference 555");
  EXPECT_EQ(counts(), before);
  EXPECT_EQ(repo_->get_ilc_session(session_)->iteration, 0);
}

TEST_P(IlcSteps, FailingNextSignalInsertRollsBackTrialAndIteration) {
  database().refuse("ilc_signals", "INSERT", "NEW.iteration = 1");
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_ilc_step(session_, make_ilc_step(axis_, reference_, 0)),
                       StorageError::Kind::kConflict, "refused by test");
  Counts after = counts();
  // A PostgreSQL sequence is not transactional: the trial row that was inserted and rolled back
  // took an id (docs/storage.md). Nothing else may differ.
  if (!sqlite()) after.trial_sequence = before.trial_sequence;
  EXPECT_EQ(after, before);
}

TEST_P(IlcSteps, TrialOnAnotherAxisIsInvalidArgumentAndWritesNothing) {
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Counts before = counts();
  try {
    repo_->record_ilc_step(session_, make_ilc_step(other, reference_, 0));
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "trial.axis_id");
  }
  EXPECT_EQ(counts(), before);
}

TEST_P(IlcSteps, TrialSignalOfTheWrongLengthIsInvalidArgumentAndWritesNothing) {
  IlcStep step = make_ilc_step(axis_, reference_, 0);
  step.trial.signals.push_back({"y", random_signal(step.trial.length + 1, 1, 5)});
  const Counts before = counts();
  try {
    repo_->record_ilc_step(session_, step);
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "signals.y");
  }
  EXPECT_EQ(counts(), before);
}

TEST_P(IlcSteps, OfConcurrentStepsFromOneIterationExactlyOneWins) {
  constexpr int kThreads = 4;
  std::atomic<int> won{0};
  std::atomic<int> conflicts{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      try {
        repo_->record_ilc_step(session_, make_ilc_step(axis_, reference_, 0));
        ++won;
      } catch (const StorageError& error) {
        if (error.kind() == StorageError::Kind::kConflict) ++conflicts;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(won, 1);
  EXPECT_EQ(conflicts, kThreads - 1);
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trials"), 1);
  EXPECT_EQ(raw.count("ilc_iterations"), 1);
  EXPECT_EQ(raw.count("ilc_signals"), 2);
}

TEST_P(IlcSteps, CorruptIlcSignalIsCorruptNamingTheSessionAndIteration) {
  repo_->record_ilc_step(session_, make_ilc_step(axis_, reference_, 0));
  {
    RawAccess& raw = database();
    raw.exec("UPDATE ilc_signals SET data = substr(data, 1, 7) WHERE iteration = 1");
  }
  EXPECT_STORAGE_ERROR(repo_->get_ilc_signal(session_, 1), StorageError::Kind::kCorrupt,
                       "ILC session " + std::to_string(session_) + ", signal of iteration 1");
  EXPECT_TRUE(repo_->get_ilc_signal(session_, 0));
}

FFTUNE_ON_EVERY_BACKEND(IlcSteps);

}  // namespace
}  // namespace fftune::storage::testing
