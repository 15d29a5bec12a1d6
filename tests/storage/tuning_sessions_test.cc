// Repository (every backend): tuning sessions (create, get, list, status), their steps and tasks, and
// delete_axis.
#include <atomic>
#include <thread>

#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class TuningSessions : public RepositoryTest {
 protected:
  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
    axis_ = repo_->create_axis(make_axis("x")).id;
    reference_ = repo_->create_reference(make_reference("p2p")).id;
  }
  TuningSessionRecord session(Id id) {
    std::optional<TuningSessionRecord> record = repo_->get_tuning_session(id);
    if (!record) throw std::runtime_error("tuning session " + std::to_string(id) + " is missing");
    return *record;
  }
  /// Expects fftune::InvalidArgument with this field from statement.
  template <typename Statement>
  static void expect_invalid_argument(Statement statement, const std::string& field) {
    try {
      statement();
      ADD_FAILURE() << "no InvalidArgument for " << field;
    } catch (const InvalidArgument& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
  }
  Id axis_ = 0;
  Id reference_ = 0;
};

TEST_P(TuningSessions, CreateReturnsTheRecordAtIterationZeroWithStamps) {
  const NewTuningSession input = make_tuning_session(axis_);
  const TuningSessionRecord created = repo_->create_tuning_session(input);
  EXPECT_GT(created.id, 0);
  EXPECT_EQ(created.axis_id, axis_);
  EXPECT_EQ(created.method, "iv");
  EXPECT_EQ(created.stage, "sim");
  EXPECT_EQ(created.settings_json, input.settings_json);
  EXPECT_EQ(created.theta_json, "[0,0,0]");
  EXPECT_EQ(created.status, "waiting_for_trial");
  EXPECT_EQ(created.status_reason, "");
  EXPECT_EQ(created.iteration, 0);
  EXPECT_EQ(created.stamp.created_by, "local");
  EXPECT_FALSE(created.stamp.created_at.empty());
  EXPECT_EQ(created.updated_at, created.stamp.created_at);
}

TEST_P(TuningSessions, GetReturnsEveryFieldAfterReopen) {
  NewTuningSession input = make_tuning_session(axis_, "mdi", "lab");
  input.settings_json = R"({"taps":40,"we":1,"wu":1e-9,"name":"ünïcode it's ✓"})";
  input.theta_json = "[1.0000000000000002,-0.0,5e-324]";
  input.status = "running";
  input.created_by = "alice";
  const TuningSessionRecord created = repo_->create_tuning_session(input);
  reopen();
  const TuningSessionRecord stored = session(created.id);
  EXPECT_EQ(stored.id, created.id);
  EXPECT_EQ(stored.axis_id, axis_);
  EXPECT_EQ(stored.method, "mdi");
  EXPECT_EQ(stored.stage, "lab");
  EXPECT_EQ(stored.settings_json, input.settings_json);
  EXPECT_EQ(stored.theta_json, input.theta_json);  // text: not reformatted
  EXPECT_EQ(stored.status, "running");
  EXPECT_EQ(stored.status_reason, "");
  EXPECT_EQ(stored.iteration, 0);
  EXPECT_EQ(stored.stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(stored.stamp.created_by, "alice");
  EXPECT_EQ(stored.updated_at, created.updated_at);
}

TEST_P(TuningSessions, EveryMethodAndStageIsStored) {
  for (const char* method : {"iv", "basis", "mdi"}) {
    for (const char* stage : {"sim", "lab"}) {
      const Id id = repo_->create_tuning_session(make_tuning_session(axis_, method, stage)).id;
      EXPECT_EQ(session(id).method, method);
      EXPECT_EQ(session(id).stage, stage);
    }
  }
  EXPECT_EQ(repo_->list_tuning_sessions({}).total, 6);
}

TEST_P(TuningSessions, GetMissingIsNulloptWithNoTasks) {
  EXPECT_FALSE(repo_->get_tuning_session(99));
  EXPECT_TRUE(repo_->list_tuning_tasks(99).empty());
}

TEST_P(TuningSessions, CreateOnAMissingAxisIsAConflictNamingItAndWritesNothing) {
  EXPECT_STORAGE_ERROR(repo_->create_tuning_session(make_tuning_session(404)), StorageError::Kind::kConflict,
                       "axis 404 does not exist (tuning session not stored)");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("tuning_sessions"), 0);
  EXPECT_EQ(raw.last_id("tuning_sessions"), "");
}

TEST_P(TuningSessions, UnknownMethodOrStageIsInvalidArgumentNamingItAndWritesNothing) {
  expect_invalid_argument([&] { repo_->create_tuning_session(make_tuning_session(axis_, "IV")); }, "method");
  expect_invalid_argument([&] { repo_->create_tuning_session(make_tuning_session(axis_, "")); }, "method");
  expect_invalid_argument([&] { repo_->create_tuning_session(make_tuning_session(axis_, "iv", "virtual")); },
                          "stage");
  try {
    repo_->create_tuning_session(make_tuning_session(axis_, "ilc"));
    ADD_FAILURE() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.reason(), R"(is "ilc", must be one of "iv", "basis", "mdi")");
  }
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("tuning_sessions"), 0);
}

TEST_P(TuningSessions, SetStatusChangesStatusReasonAndUpdatedAtOnly) {
  const TuningSessionRecord created = repo_->create_tuning_session(make_tuning_session(axis_));
  EXPECT_TRUE(repo_->set_tuning_session_status(created.id, "diverged", "u_limit exceeded"));
  const TuningSessionRecord stored = session(created.id);
  EXPECT_EQ(stored.status, "diverged");
  EXPECT_EQ(stored.status_reason, "u_limit exceeded");
  EXPECT_GT(stored.updated_at, created.updated_at);
  EXPECT_EQ(stored.stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(stored.iteration, 0);
  EXPECT_EQ(stored.theta_json, created.theta_json);
}

TEST_P(TuningSessions, SetStatusOfAMissingSessionIsFalseAndWritesNothing) {
  const Id id = repo_->create_tuning_session(make_tuning_session(axis_)).id;
  EXPECT_FALSE(repo_->set_tuning_session_status(id + 1, "stopped", ""));
  EXPECT_EQ(session(id).status, "waiting_for_trial");
}

TEST_P(TuningSessions, StatusIsPerSession) {
  const Id a = repo_->create_tuning_session(make_tuning_session(axis_)).id;
  const Id b = repo_->create_tuning_session(make_tuning_session(axis_)).id;
  ASSERT_TRUE(repo_->set_tuning_session_status(b, "stopped", "by the user"));
  EXPECT_EQ(session(a).status, "waiting_for_trial");
  EXPECT_EQ(session(b).status, "stopped");
}

// --- lists -----------------------------------------------------------------------------------------

class TuningSessionLists : public TuningSessions {
 protected:
  void SetUp() override {
    TuningSessions::SetUp();
    if (IsSkipped()) return;
    other_axis_ = repo_->create_axis(make_axis("y")).id;
    // axis_: 3 sessions (the middle one stopped); other_axis_: 1.
    for (const char* method : {"iv", "basis", "mdi"}) {
      ids_.push_back(repo_->create_tuning_session(make_tuning_session(axis_, method)).id);
    }
    ids_.push_back(repo_->create_tuning_session(make_tuning_session(other_axis_)).id);
    repo_->set_tuning_session_status(ids_[1], "stopped", "");
  }
  static std::vector<Id> ids(const Page<TuningSessionRecord>& page) {
    std::vector<Id> result;
    for (const TuningSessionRecord& record : page.items) result.push_back(record.id);
    return result;
  }
  std::vector<Id> ids_;
  Id other_axis_ = 0;
};

TEST_P(TuningSessionLists, ListsEverythingNewestFirstWithEveryField) {
  const Page<TuningSessionRecord> page = repo_->list_tuning_sessions({});
  EXPECT_EQ(page.total, 4);
  EXPECT_EQ(ids(page), (std::vector<Id>{ids_[3], ids_[2], ids_[1], ids_[0]}));
  const TuningSessionRecord stored = session(ids_[1]);
  const TuningSessionRecord& listed = page.items[2];
  EXPECT_EQ(listed.axis_id, stored.axis_id);
  EXPECT_EQ(listed.method, "basis");
  EXPECT_EQ(listed.stage, stored.stage);
  EXPECT_EQ(listed.settings_json, stored.settings_json);
  EXPECT_EQ(listed.theta_json, stored.theta_json);
  EXPECT_EQ(listed.status, "stopped");
  EXPECT_EQ(listed.stamp.created_at, stored.stamp.created_at);
  EXPECT_EQ(listed.updated_at, stored.updated_at);
}

TEST_P(TuningSessionLists, FiltersByAxisAndStatus) {
  TuningSessionQuery query;
  query.axis_id = axis_;
  EXPECT_EQ(ids(repo_->list_tuning_sessions(query)), (std::vector<Id>{ids_[2], ids_[1], ids_[0]}));
  query.status = "waiting_for_trial";
  const Page<TuningSessionRecord> page = repo_->list_tuning_sessions(query);
  EXPECT_EQ(page.total, 2);
  EXPECT_EQ(ids(page), (std::vector<Id>{ids_[2], ids_[0]}));
  TuningSessionQuery by_status;
  by_status.status = "stopped";
  EXPECT_EQ(ids(repo_->list_tuning_sessions(by_status)), (std::vector<Id>{ids_[1]}));
  TuningSessionQuery other;
  other.axis_id = other_axis_;
  EXPECT_EQ(ids(repo_->list_tuning_sessions(other)), (std::vector<Id>{ids_[3]}));
  TuningSessionQuery nothing;
  nothing.status = "stopped' OR '1'='1";  // bound, not spliced
  EXPECT_EQ(repo_->list_tuning_sessions(nothing).total, 0);
}

TEST_P(TuningSessionLists, PaginatesWithClampedLimitAndOffsetAndKeepsTheTotal) {
  TuningSessionQuery query;
  query.limit = 0;    // → 1
  query.offset = -2;  // → 0
  const Page<TuningSessionRecord> first = repo_->list_tuning_sessions(query);
  EXPECT_EQ(first.total, 4);
  EXPECT_EQ(ids(first), (std::vector<Id>{ids_[3]}));
  query.limit = 2;
  query.offset = 1;
  const Page<TuningSessionRecord> middle = repo_->list_tuning_sessions(query);
  EXPECT_EQ(middle.total, 4);
  EXPECT_EQ(ids(middle), (std::vector<Id>{ids_[2], ids_[1]}));
  query.offset = 3;
  EXPECT_EQ(ids(repo_->list_tuning_sessions(query)), (std::vector<Id>{ids_[0]}));
  query.offset = 100;
  const Page<TuningSessionRecord> past_end = repo_->list_tuning_sessions(query);
  EXPECT_TRUE(past_end.items.empty());
  EXPECT_EQ(past_end.total, 4);
}

// --- steps -----------------------------------------------------------------------------------------

class TuningSteps : public TuningSessions {
 protected:
  void SetUp() override {
    TuningSessions::SetUp();
    if (IsSkipped()) return;
    session_ = repo_->create_tuning_session(make_tuning_session(axis_)).id;
  }

  /// Row counts of every table a step writes, the trials id sequence and the session's state.
  struct Counts {
    std::int64_t trials, trial_signals, tasks;
    std::string trial_sequence, session;
    bool operator==(const Counts&) const = default;
  };
  Counts counts() {
    RawAccess& raw = database();
    return Counts{raw.count("trials"), raw.count("trial_signals"), raw.count("tuning_tasks"),
                  raw.last_id("trials"),
                  raw.text("SELECT iteration || ' ' || theta_json || ' ' || status || ' ' || status_reason || ' ' || "
                           "updated_at FROM tuning_sessions WHERE id = " +
                           std::to_string(session_))};
  }

  Id session_ = 0;
};

TEST_P(TuningSteps, StoresTheTrialBitExactAndTheTaskAndAdvancesTheSession) {
  const TuningSessionRecord before = session(session_);
  TuningStep step = make_tuning_step(axis_, reference_, 0, 300);
  step.status = "stopped";
  step.status_reason = "max_tasks reached";
  const Id trial_id = repo_->record_tuning_step(session_, step);

  const std::optional<TrialRecord> trial = repo_->get_trial(trial_id, true);
  ASSERT_TRUE(trial);
  EXPECT_EQ(trial->axis_id, axis_);
  EXPECT_EQ(trial->reference_id, reference_);
  EXPECT_EQ(trial->applied_json, step.trial.applied_json);
  EXPECT_EQ(trial->metrics_json, step.trial.metrics_json);
  EXPECT_EQ(trial->length, 300);
  ASSERT_EQ(trial->signals.size(), step.trial.signals.size());
  for (std::size_t i = 0; i < trial->signals.size(); ++i) {
    EXPECT_EQ(trial->signals[i].name, step.trial.signals[i].name);
    EXPECT_TRUE(bit_exact(step.trial.signals[i].signal, trial->signals[i].signal)) << trial->signals[i].name;
  }

  const std::vector<TuningTaskRecord> tasks = repo_->list_tuning_tasks(session_);
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].iteration, 0);
  EXPECT_EQ(tasks[0].reference_id, reference_);
  EXPECT_EQ(tasks[0].trial_id, trial_id);
  EXPECT_EQ(tasks[0].theta_json, step.task_theta_json);
  EXPECT_EQ(tasks[0].metrics_json, step.metrics_json);

  const TuningSessionRecord after = session(session_);
  EXPECT_EQ(after.iteration, 1);
  EXPECT_EQ(after.theta_json, step.next_theta_json);
  EXPECT_EQ(after.status, "stopped");
  EXPECT_EQ(after.status_reason, "max_tasks reached");
  EXPECT_EQ(after.stamp.created_at, before.stamp.created_at);
  EXPECT_GT(after.updated_at, before.updated_at);
  // One timestamp stamps the trial, the task and the session.
  EXPECT_EQ(tasks[0].created_at, trial->stamp.created_at);
  EXPECT_EQ(after.updated_at, trial->stamp.created_at);
  // The untouched fields stay.
  EXPECT_EQ(after.method, before.method);
  EXPECT_EQ(after.settings_json, before.settings_json);
}

TEST_P(TuningSteps, StepsAdvanceIterationAndThetaAndListTasksInOrderAfterReopen) {
  // Each task may run another reference: alternate between two.
  const Id second_reference = repo_->create_reference(make_reference("star", "star", 80, 2)).id;
  std::vector<TuningStep> steps;
  std::vector<Id> trials;
  for (int j = 0; j < 4; ++j) {
    steps.push_back(make_tuning_step(axis_, j % 2 == 0 ? reference_ : second_reference, j, 40 + j));
    trials.push_back(repo_->record_tuning_step(session_, steps.back()));
    EXPECT_EQ(session(session_).iteration, j + 1);
    EXPECT_EQ(session(session_).theta_json, tuning_theta(j + 1));
  }
  reopen();
  const std::vector<TuningTaskRecord> tasks = repo_->list_tuning_tasks(session_);
  ASSERT_EQ(tasks.size(), 4u);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(tasks[j].iteration, static_cast<int>(j));
    EXPECT_EQ(tasks[j].reference_id, *steps[j].trial.reference_id);
    EXPECT_EQ(tasks[j].trial_id, trials[j]);
    EXPECT_EQ(tasks[j].theta_json, tuning_theta(static_cast<int>(j)));
    EXPECT_EQ(tasks[j].metrics_json, steps[j].metrics_json);
    if (j > 0) {
      EXPECT_GT(tasks[j].created_at, tasks[j - 1].created_at);
    }
    const std::optional<TrialRecord> trial = repo_->get_trial(trials[j], true);
    ASSERT_TRUE(trial) << j;
    EXPECT_EQ(trial->reference_id, steps[j].trial.reference_id);
    ASSERT_EQ(trial->signals.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_TRUE(bit_exact(steps[j].trial.signals[i].signal, trial->signals[i].signal)) << j << " " << i;
    }
  }
  const TuningSessionRecord stored = session(session_);
  EXPECT_EQ(stored.iteration, 4);
  EXPECT_EQ(stored.theta_json, tuning_theta(4));
  EXPECT_EQ(stored.status_reason, "task 3 learned");
  TrialQuery query;
  query.axis_id = axis_;
  EXPECT_EQ(repo_->list_trials(query).total, 4);
}

TEST_P(TuningSteps, TasksBelongToTheirSession) {
  const Id other = repo_->create_tuning_session(make_tuning_session(axis_, "basis")).id;
  const Id a = repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0));
  const Id b = repo_->record_tuning_step(other, make_tuning_step(axis_, reference_, 0));
  const Id c = repo_->record_tuning_step(other, make_tuning_step(axis_, reference_, 1));
  const std::vector<TuningTaskRecord> mine = repo_->list_tuning_tasks(session_);
  const std::vector<TuningTaskRecord> theirs = repo_->list_tuning_tasks(other);
  ASSERT_EQ(mine.size(), 1u);
  EXPECT_EQ(mine[0].trial_id, a);
  ASSERT_EQ(theirs.size(), 2u);
  EXPECT_EQ(theirs[0].trial_id, b);
  EXPECT_EQ(theirs[1].trial_id, c);
  EXPECT_EQ(session(session_).iteration, 1);
  EXPECT_EQ(session(other).iteration, 2);
}

TEST_P(TuningSteps, StaleExpectedIterationIsAConflictAndWritesNothing) {
  repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0));
  const Counts before = counts();
  for (const int stale : {0, 2}) {
    EXPECT_STORAGE_ERROR(repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, stale)),
                         StorageError::Kind::kConflict,
                         "tuning session " + std::to_string(session_) + " is at iteration 1, not " +
                             std::to_string(stale));
  }
  EXPECT_EQ(counts(), before);
}

TEST_P(TuningSteps, MissingSessionIsAConflictNamingItAndWritesNothing) {
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_tuning_step(999, make_tuning_step(axis_, reference_, 0)),
                       StorageError::Kind::kConflict, "tuning session 999 does not exist");
  EXPECT_EQ(counts(), before);
}

TEST_P(TuningSteps, TrialOnAnotherAxisIsInvalidArgumentAndWritesNothing) {
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Counts before = counts();
  expect_invalid_argument([&] { repo_->record_tuning_step(session_, make_tuning_step(other, reference_, 0)); },
                          "trial.axis_id");
  EXPECT_EQ(counts(), before);
}

TEST_P(TuningSteps, TrialWithoutAReferenceIsInvalidArgumentAndWritesNothing) {
  const Counts before = counts();
  expect_invalid_argument([&] { repo_->record_tuning_step(session_, make_tuning_step(axis_, std::nullopt, 0)); },
                          "trial.reference_id");
  EXPECT_EQ(counts(), before);
}

TEST_P(TuningSteps, TrialWithAMissingReferenceIsAConflictNamingItAndWritesNothing) {
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_tuning_step(session_, make_tuning_step(axis_, Id{555}, 0)),
                       StorageError::Kind::kConflict, "reference 555 does not exist");
  EXPECT_EQ(counts(), before);
  EXPECT_EQ(session(session_).iteration, 0);
}

TEST_P(TuningSteps, TrialSignalOfTheWrongLengthIsInvalidArgumentAndWritesNothing) {
  TuningStep step = make_tuning_step(axis_, reference_, 0);
  step.trial.signals.push_back({"y", random_signal(step.trial.length + 1, 1, 5)});
  const Counts before = counts();
  expect_invalid_argument([&] { repo_->record_tuning_step(session_, step); }, "signals.y");
  EXPECT_EQ(counts(), before);
}

TEST_P(TuningSteps, FailingSessionUpdateRollsBackTheTrialAndTheTask) {
  database().refuse("tuning_sessions", "UPDATE", "1 = 1");
  const Counts before = counts();
  EXPECT_STORAGE_ERROR(repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0)),
                       StorageError::Kind::kConflict, "refused by test");
  Counts after = counts();
  if (!sqlite()) after.trial_sequence = before.trial_sequence;  // not transactional in PostgreSQL (docs/storage.md)
  EXPECT_EQ(after, before);
}

TEST_P(TuningSteps, OfConcurrentStepsFromOneIterationExactlyOneWins) {
  constexpr int kThreads = 4;
  std::atomic<int> won{0};
  std::atomic<int> conflicts{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      try {
        repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0));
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
  EXPECT_EQ(raw.count("tuning_tasks"), 1);
  EXPECT_EQ(session(session_).iteration, 1);
}

// --- delete_axis -----------------------------------------------------------------------------------

TEST_P(TuningSteps, DeleteAxisWithoutCascadeRefusesWhileOnlyATuningSessionExists) {
  EXPECT_EQ(repo_->delete_axis(axis_, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_axis(axis_));
  EXPECT_TRUE(repo_->get_tuning_session(session_));
}

TEST_P(TuningSteps, DeleteAxisRefusesThenCascadesToSessionsTasksAndTrials) {
  // On axis_: the session with two tasks, a second session, an ILC session and a controller
  // evaluated in one of the tasks' trials (every kind of dependent at once, so the order of the
  // deletes is exercised). On other: a session with a task, which stays.
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Id first = repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0));
  repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 1));
  const Id second = repo_->create_tuning_session(make_tuning_session(axis_, "mdi", "lab")).id;
  const Id ilc = repo_->create_ilc_session(make_ilc_session(axis_, reference_)).id;
  repo_->record_ilc_step(ilc, make_ilc_step(axis_, reference_, 0));
  const Id controller = repo_->create_controller(make_controller(axis_)).id;
  repo_->add_controller_evaluation(make_evaluation(controller, reference_, 1e-6, first));
  const Id kept = repo_->create_tuning_session(make_tuning_session(other)).id;
  const TuningStep kept_step = make_tuning_step(other, reference_, 0);
  const Id kept_trial = repo_->record_tuning_step(kept, kept_step);

  EXPECT_EQ(repo_->delete_axis(axis_, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_tuning_session(session_));
  EXPECT_EQ(repo_->list_tuning_tasks(session_).size(), 2u);

  EXPECT_EQ(repo_->delete_axis(axis_, true), DeleteOutcome::kDeleted);
  EXPECT_FALSE(repo_->get_axis(axis_));
  EXPECT_FALSE(repo_->get_tuning_session(session_));
  EXPECT_FALSE(repo_->get_tuning_session(second));
  EXPECT_TRUE(repo_->list_tuning_tasks(session_).empty());
  EXPECT_FALSE(repo_->get_trial(first, false));
  TuningSessionQuery on_axis;
  on_axis.axis_id = axis_;
  EXPECT_EQ(repo_->list_tuning_sessions(on_axis).total, 0);

  ASSERT_TRUE(repo_->get_tuning_session(kept));
  const std::vector<TuningTaskRecord> kept_tasks = repo_->list_tuning_tasks(kept);
  ASSERT_EQ(kept_tasks.size(), 1u);
  EXPECT_EQ(kept_tasks[0].trial_id, kept_trial);
  const std::optional<TrialRecord> trial = repo_->get_trial(kept_trial, true);
  ASSERT_TRUE(trial);
  EXPECT_TRUE(bit_exact(kept_step.trial.signals[0].signal, trial->signals[0].signal));
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("tuning_sessions"), 1);
  EXPECT_EQ(raw.count("tuning_tasks"), 1);
  EXPECT_EQ(raw.count("trials"), 1);
  EXPECT_EQ(raw.count("trial_signals"), 2);
  EXPECT_EQ(raw.count("ilc_sessions"), 0);
  EXPECT_EQ(raw.count("controllers"), 0);
}

TEST_P(TuningSteps, StrayDeletesOfASessionAxisOrATaskTrialAreRefusedByTheForeignKeys) {
  // Nothing but the session refers to the axis yet.
  EXPECT_NE(database().error_of("DELETE FROM axes WHERE id = " + std::to_string(axis_)).find("foreign key"),
            std::string::npos);
  // Nothing but the task refers to the trial (its signals go by ON DELETE CASCADE).
  const Id trial = repo_->record_tuning_step(session_, make_tuning_step(axis_, reference_, 0));
  EXPECT_NE(database().error_of("DELETE FROM trials WHERE id = " + std::to_string(trial)).find("foreign key"),
            std::string::npos);
  EXPECT_EQ(repo_->list_tuning_tasks(session_).size(), 1u);
  EXPECT_TRUE(repo_->get_trial(trial, false));
}

FFTUNE_ON_EVERY_BACKEND(TuningSessions);
FFTUNE_ON_EVERY_BACKEND(TuningSessionLists);
FFTUNE_ON_EVERY_BACKEND(TuningSteps);

}  // namespace
}  // namespace fftune::storage::testing
