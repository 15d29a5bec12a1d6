// Repository (every backend): the job queue (create, claim, leases, progress, finish, cancel, requeue, signals).
#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Jobs : public RepositoryTest {
 protected:
  /// A job claimed by "w1" (the only queued one).
  Id running_job() {
    const Id id = repo_->create_job(make_job()).id;
    const std::optional<JobRecord> claimed = repo_->claim_next_job("w1", kLease);
    EXPECT_TRUE(claimed && claimed->id == id);
    return id;
  }
  JobRecord job(Id id) {
    std::optional<JobRecord> record = repo_->get_job(id);
    if (!record) throw std::runtime_error("job " + std::to_string(id) + " is missing");
    return *record;
  }
};

// release_job: what a daemon that is shutting down does with the jobs it cut short — queued at
// once, not waiting for the lease, and the interrupted attempt not counted; refused for a job
// that is not running under that worker; a job whose cancel was requested ends cancelled.
TEST_P(Jobs, ReleaseQueuesTheJobAtOnceWithoutCountingTheAttempt) {
  const Id id = running_job();
  ASSERT_EQ(job(id).attempts, 1);
  EXPECT_FALSE(repo_->release_job(id, "w2", "not its job"));
  EXPECT_EQ(job(id).status, "running");
  ASSERT_TRUE(repo_->release_job(id, "w1", "interrupted by the shutdown of w1; queued again"));
  const JobRecord released = job(id);
  EXPECT_EQ(released.status, "queued");
  EXPECT_EQ(released.attempts, 0);
  EXPECT_EQ(released.worker, "");
  EXPECT_EQ(released.message, "interrupted by the shutdown of w1; queued again");
  EXPECT_TRUE(released.started_at.empty());
  EXPECT_FALSE(repo_->release_job(id, "w1", "again"));  // no longer running
  const std::optional<JobRecord> again = repo_->claim_next_job("w3", kLease);
  ASSERT_TRUE(again && again->id == id);
  EXPECT_EQ(again->attempts, 1);
  repo_->request_job_cancel(id);
  ASSERT_TRUE(repo_->release_job(id, "w3", "shutdown"));
  EXPECT_EQ(job(id).status, "cancelled");
  EXPECT_FALSE(job(id).finished_at.empty());
}

TEST_P(Jobs, CreateIsQueuedWithDefaults) {
  const JobRecord created = repo_->create_job(make_job("bode"));
  EXPECT_GT(created.id, 0);
  EXPECT_EQ(created.kind, "bode");
  EXPECT_EQ(created.status, "queued");
  EXPECT_EQ(created.progress, 0.0);
  EXPECT_EQ(created.result_json, "{}");
  EXPECT_EQ(created.attempts, 0);
  EXPECT_FALSE(created.cancel_requested);
  EXPECT_FALSE(created.axis_id);
  EXPECT_EQ(created.updated_at, created.stamp.created_at);
}

TEST_P(Jobs, GetReturnsWhatWasCreatedAfterReopen) {
  const Id axis = repo_->create_axis(make_axis("x")).id;
  const JobRecord created = repo_->create_job(make_job("simulate", axis));
  reopen();
  const JobRecord stored = job(created.id);
  EXPECT_EQ(stored.kind, "simulate");
  EXPECT_EQ(stored.params_json, created.params_json);
  EXPECT_EQ(stored.axis_id, axis);
  EXPECT_EQ(stored.status, "queued");
  EXPECT_EQ(stored.progress, 0.0);
  EXPECT_EQ(stored.message, "");
  EXPECT_EQ(stored.error, "");
  EXPECT_EQ(stored.result_json, "{}");
  EXPECT_EQ(stored.worker, "");
  EXPECT_EQ(stored.attempts, 0);
  EXPECT_EQ(stored.stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(stored.stamp.created_by, "local");
  EXPECT_EQ(stored.started_at, "");
  EXPECT_EQ(stored.finished_at, "");
  EXPECT_EQ(stored.updated_at, created.updated_at);
}

TEST_P(Jobs, MissingAxisIsAConflictNamingTheIdAndWritesNothing) {
  EXPECT_STORAGE_ERROR(repo_->create_job(make_job("simulate", 31)), StorageError::Kind::kConflict, "axis 31");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("jobs"), 0);
}

TEST_P(Jobs, GetMissingIsNullopt) { EXPECT_FALSE(repo_->get_job(12)); }

// The long poll's cheap read: the status as get_job has it, through the job's life.
TEST_P(Jobs, StatusAloneFollowsTheJobThroughItsLife) {
  EXPECT_FALSE(repo_->get_job_status(12));
  const Id id = repo_->create_job(make_job()).id;
  EXPECT_EQ(repo_->get_job_status(id), "queued");
  ASSERT_TRUE(repo_->claim_next_job("w1", kLease));
  EXPECT_EQ(repo_->get_job_status(id), "running");
  repo_->finish_job(id, "w1", "failed", "{}", "diverged", {});
  EXPECT_EQ(repo_->get_job_status(id), "failed");
  EXPECT_EQ(repo_->get_job_status(id), job(id).status);
}

TEST_P(Jobs, ListsNewestFirstWithFilters) {
  const Id axis = repo_->create_axis(make_axis("x")).id;
  const Id a = repo_->create_job(make_job("simulate", axis)).id;
  const Id b = repo_->create_job(make_job("bode")).id;
  const Id c = repo_->create_job(make_job("simulate")).id;
  repo_->request_job_cancel(b);
  const Page<JobRecord> all = repo_->list_jobs({});
  EXPECT_EQ(all.total, 3);
  ASSERT_EQ(all.items.size(), 3u);
  EXPECT_EQ(all.items[0].id, c);
  EXPECT_EQ(all.items[2].id, a);
  JobQuery query;
  query.kind = "simulate";
  EXPECT_EQ(repo_->list_jobs(query).total, 2);
  query.axis_id = axis;
  const Page<JobRecord> on_axis = repo_->list_jobs(query);
  ASSERT_EQ(on_axis.items.size(), 1u);
  EXPECT_EQ(on_axis.items[0].id, a);
  JobQuery cancelled;
  cancelled.status = "cancelled";
  const Page<JobRecord> page = repo_->list_jobs(cancelled);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, b);
}

TEST_P(Jobs, ClaimHandsOutTheOldestQueuedJobFirst) {
  std::vector<Id> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(repo_->create_job(make_job()).id);
  for (const Id expected : ids) {
    const std::optional<JobRecord> claimed = repo_->claim_next_job("w1", kLease);
    ASSERT_TRUE(claimed);
    EXPECT_EQ(claimed->id, expected);
  }
  EXPECT_FALSE(repo_->claim_next_job("w1", kLease));
}

TEST_P(Jobs, ClaimMarksTheJobRunningForTheWorker) {
  const JobRecord created = repo_->create_job(make_job());
  const std::optional<JobRecord> claimed = repo_->claim_next_job("fftuned-1234/worker-0", kLease);
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->status, "running");
  EXPECT_EQ(claimed->worker, "fftuned-1234/worker-0");
  EXPECT_EQ(claimed->attempts, 1);
  EXPECT_FALSE(claimed->started_at.empty());
  EXPECT_EQ(claimed->updated_at, claimed->started_at);
  EXPECT_GT(claimed->started_at, created.stamp.created_at);
  EXPECT_EQ(claimed->finished_at, "");
  const JobRecord stored = job(created.id);
  EXPECT_EQ(stored.status, "running");
  EXPECT_EQ(stored.worker, claimed->worker);
  EXPECT_EQ(stored.started_at, claimed->started_at);
}

TEST_P(Jobs, ClaimOfAnEmptyQueueIsNulloptAndWritesNothing) {
  repo_->create_job(make_job());
  repo_->claim_next_job("w1", kLease);
  EXPECT_FALSE(repo_->claim_next_job("w2", kLease));
  EXPECT_EQ(repo_->list_jobs({}).items[0].worker, "w1");
}

TEST_P(Jobs, ClaimSkipsCancelledJobs) {
  const Id cancelled = repo_->create_job(make_job()).id;
  const Id next = repo_->create_job(make_job()).id;
  ASSERT_EQ(repo_->request_job_cancel(cancelled), CancelOutcome::kCancelled);
  const std::optional<JobRecord> claimed = repo_->claim_next_job("w1", kLease);
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, next);
}

TEST_P(Jobs, ProgressIsStoredWithItsMessage) {
  const Id id = running_job();
  EXPECT_FALSE(repo_->update_job_progress(id, "w1", 0.25, "simulating 1/4"));
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.progress, 0.25);
  EXPECT_EQ(stored.message, "simulating 1/4");
  EXPECT_GT(stored.updated_at, stored.started_at);
}

TEST_P(Jobs, ProgressIsClampedToZeroThroughOne) {
  const Id id = running_job();
  repo_->update_job_progress(id, "w1", 1.7, "over");
  EXPECT_EQ(job(id).progress, 1.0);
  repo_->update_job_progress(id, "w1", -0.3, "under");
  EXPECT_EQ(job(id).progress, 0.0);
  repo_->update_job_progress(id, "w1", 0.5, "half");
  repo_->update_job_progress(id, "w1", std::numeric_limits<double>::quiet_NaN(), "nan keeps");
  EXPECT_EQ(job(id).progress, 0.5);
  EXPECT_EQ(job(id).message, "nan keeps");
}

TEST_P(Jobs, CancelFlagRoundTripsThroughProgress) {
  const Id id = running_job();
  EXPECT_FALSE(repo_->update_job_progress(id, "w1", 0.1, "a"));
  EXPECT_EQ(repo_->request_job_cancel(id), CancelOutcome::kRequested);
  EXPECT_TRUE(repo_->update_job_progress(id, "w1", 0.2, "b"));
  const JobRecord stored = job(id);
  EXPECT_TRUE(stored.cancel_requested);
  EXPECT_EQ(stored.status, "running");
  EXPECT_EQ(stored.progress, 0.2);
}

TEST_P(Jobs, ProgressOfAJobThatIsNotRunningIsIgnoredAndSaysStop) {
  const Id queued = repo_->create_job(make_job()).id;
  const JobRecord before = job(queued);
  EXPECT_TRUE(repo_->update_job_progress(queued, "w1", 0.5, "not mine"));
  const JobRecord after = job(queued);
  EXPECT_EQ(after.progress, 0.0);
  EXPECT_EQ(after.message, "");
  EXPECT_EQ(after.updated_at, before.updated_at);
  EXPECT_TRUE(repo_->update_job_progress(4711, "w1", 0.5, "missing"));
}

TEST_P(Jobs, ProgressOfAFinishedJobIsIgnored) {
  const Id id = running_job();
  repo_->finish_job(id, "w1", "failed", "", "boom", {});
  EXPECT_TRUE(repo_->update_job_progress(id, "w1", 0.9, "late"));
  EXPECT_EQ(job(id).message, "");
}

TEST_P(Jobs, SucceededSetsProgressOneResultAndFinishedAt) {
  const Id id = running_job();
  repo_->update_job_progress(id, "w1", 0.4, "working");
  repo_->finish_job(id, "w1", "succeeded", R"({"rms":[1e-7]})", "", {});
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.status, "succeeded");
  EXPECT_EQ(stored.progress, 1.0);
  EXPECT_EQ(stored.result_json, R"({"rms":[1e-7]})");
  EXPECT_EQ(stored.error, "");
  EXPECT_FALSE(stored.finished_at.empty());
  EXPECT_EQ(stored.updated_at, stored.finished_at);
}

TEST_P(Jobs, FailedKeepsProgressAndStoresTheError) {
  const Id id = running_job();
  repo_->update_job_progress(id, "w1", 0.4, "working");
  repo_->finish_job(id, "w1", "failed", "", "solver did not converge", {});
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.status, "failed");
  EXPECT_EQ(stored.progress, 0.4);
  EXPECT_EQ(stored.error, "solver did not converge");
  EXPECT_EQ(stored.result_json, "{}");
  EXPECT_FALSE(stored.finished_at.empty());
}

TEST_P(Jobs, FinishStoresSignalsInOrderBitExactAfterReopen) {
  const Id id = running_job();
  const std::vector<NamedSignal> signals = {{"magnitude", random_signal(300, 2, 61)},
                                            {"e", random_signal(1000, 1, 62, 1e-3)},
                                            {"a_phase", random_signal(0, 3, 63)}};
  repo_->finish_job(id, "w1", "succeeded", "{}", "", signals);
  reopen();
  EXPECT_EQ(repo_->list_job_signal_names(id), (std::vector<std::string>{"magnitude", "e", "a_phase"}));
  for (const NamedSignal& named : signals) {
    const std::optional<Signal> signal = repo_->get_job_signal(id, named.name);
    ASSERT_TRUE(signal) << named.name;
    EXPECT_TRUE(bit_exact(named.signal, *signal)) << named.name;
  }
  EXPECT_FALSE(repo_->get_job_signal(id, "phase"));
}

TEST_P(Jobs, JobWithoutSignalsHasNoNames) {
  const Id id = repo_->create_job(make_job()).id;
  EXPECT_TRUE(repo_->list_job_signal_names(id).empty());
  EXPECT_FALSE(repo_->get_job_signal(id, "e"));
  EXPECT_TRUE(repo_->list_job_signal_names(999).empty());
}

TEST_P(Jobs, FinishRejectsANonTerminalStatusAndWritesNothing) {
  const Id id = running_job();
  const JobRecord before = job(id);
  for (const char* status : {"running", "queued", "done", ""}) {
    EXPECT_THROW(repo_->finish_job(id, "w1", status, "{}", "", {{"e", random_signal(4, 1, 1)}}), std::invalid_argument)
        << status;
  }
  const JobRecord after = job(id);
  EXPECT_EQ(after.status, "running");
  EXPECT_EQ(after.updated_at, before.updated_at);
  EXPECT_TRUE(repo_->list_job_signal_names(id).empty());
}

TEST_P(Jobs, FinishOfAJobThatIsNotRunningIsAConflict) {
  const Id queued = repo_->create_job(make_job()).id;
  EXPECT_STORAGE_ERROR(repo_->finish_job(queued, "w1", "succeeded", "{}", "", {}), StorageError::Kind::kConflict,
                       "is queued, not running");
  EXPECT_EQ(job(queued).status, "queued");
  EXPECT_STORAGE_ERROR(repo_->finish_job(606, "w1", "failed", "", "x", {}), StorageError::Kind::kConflict,
                       "job 606 does not exist");
}

TEST_P(Jobs, FinishWithTwoSignalsOfOneNameIsInvalidArgument) {
  const Id id = running_job();
  try {
    repo_->finish_job(id, "w1", "succeeded", "{}", "", {{"e", random_signal(4, 1, 1)}, {"e", random_signal(4, 1, 2)}});
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.field(), "signals");
  }
  EXPECT_EQ(job(id).status, "running");
}

TEST_P(Jobs, FailingSignalInsertLeavesTheJobRunning) {
  const Id id = running_job();
  database().refuse("job_signals", "INSERT", "NEW.name = 'phase'");
  EXPECT_STORAGE_ERROR(repo_->finish_job(id, "w1", "succeeded", "{}", "",
                                         {{"magnitude", random_signal(8, 1, 1)}, {"phase", random_signal(8, 1, 2)}}),
                       StorageError::Kind::kConflict, "job " + std::to_string(id) + ", signal \"phase\"");
  EXPECT_EQ(job(id).status, "running");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("job_signals"), 0);
}

TEST_P(Jobs, CancelOfAQueuedJobCancelsIt) {
  const Id id = repo_->create_job(make_job()).id;
  EXPECT_EQ(repo_->request_job_cancel(id), CancelOutcome::kCancelled);
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.status, "cancelled");
  EXPECT_FALSE(stored.finished_at.empty());
  EXPECT_EQ(stored.attempts, 0);
  EXPECT_FALSE(repo_->claim_next_job("w1", kLease));
}

TEST_P(Jobs, CancelOfARunningJobSetsTheFlagOnly) {
  const Id id = running_job();
  EXPECT_EQ(repo_->request_job_cancel(id), CancelOutcome::kRequested);
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.status, "running");
  EXPECT_TRUE(stored.cancel_requested);
  EXPECT_EQ(stored.finished_at, "");
  EXPECT_EQ(repo_->request_job_cancel(id), CancelOutcome::kRequested);  // asking twice is fine
  repo_->finish_job(id, "w1", "cancelled", "", "", {});
  EXPECT_EQ(job(id).status, "cancelled");
}

TEST_P(Jobs, CancelOfAFinishedJobIsAlreadyFinished) {
  const Id succeeded = running_job();
  repo_->finish_job(succeeded, "w1", "succeeded", "{}", "", {});
  EXPECT_EQ(repo_->request_job_cancel(succeeded), CancelOutcome::kAlreadyFinished);
  EXPECT_EQ(job(succeeded).status, "succeeded");
  EXPECT_FALSE(job(succeeded).cancel_requested);
  const Id cancelled = repo_->create_job(make_job()).id;
  repo_->request_job_cancel(cancelled);
  EXPECT_EQ(repo_->request_job_cancel(cancelled), CancelOutcome::kAlreadyFinished);
}

TEST_P(Jobs, CancelOfAMissingJobIsNotFound) {
  EXPECT_EQ(repo_->request_job_cancel(77), CancelOutcome::kNotFound);
}

// --- Leases -------------------------------------------------------------------------------------

TEST_P(Jobs, ClaimSetsALeaseOfWallClockTimeAheadOfNow) {
  repo_->create_job(make_job());
  const std::string before = format_utc_iso8601(std::chrono::system_clock::now() + std::chrono::seconds(20));
  const std::optional<JobRecord> claimed = repo_->claim_next_job("w1", std::chrono::seconds(20));
  const std::string after = format_utc_iso8601(std::chrono::system_clock::now() + std::chrono::seconds(20));
  ASSERT_TRUE(claimed);
  // The fixed clock says 2026; the lease is real time, whatever the injected clock says.
  EXPECT_GE(claimed->lease_expires_at, before);
  EXPECT_LE(claimed->lease_expires_at, after);
  EXPECT_EQ(job(claimed->id).lease_expires_at, claimed->lease_expires_at);
}

TEST_P(Jobs, QueuedAndFinishedJobsHaveNoLease) {
  const Id id = running_job();
  const Id queued = repo_->create_job(make_job()).id;
  EXPECT_EQ(job(queued).lease_expires_at, "");
  repo_->finish_job(id, "w1", "succeeded", "{}", "", {});
  EXPECT_EQ(job(id).lease_expires_at, "");
}

TEST_P(Jobs, ANonPositiveLeaseIsRefused) {
  const Id id = repo_->create_job(make_job()).id;
  EXPECT_THROW(repo_->claim_next_job("w1", std::chrono::milliseconds(0)), std::invalid_argument);
  EXPECT_EQ(job(id).status, "queued");
  ASSERT_TRUE(repo_->claim_next_job("w1", kLease));
  EXPECT_THROW(repo_->renew_job_lease(id, "w1", std::chrono::milliseconds(-5)), std::invalid_argument);
}

TEST_P(Jobs, RenewByItsWorkerExtendsTheLease) {
  repo_->create_job(make_job());
  const JobRecord claimed = *repo_->claim_next_job("w1", std::chrono::milliseconds(1000));
  const JobRecord before = job(claimed.id);
  EXPECT_TRUE(repo_->renew_job_lease(claimed.id, "w1", std::chrono::seconds(50)));
  const JobRecord after = job(claimed.id);
  EXPECT_GT(after.lease_expires_at, before.lease_expires_at);
  EXPECT_GE(after.lease_expires_at,
            format_utc_iso8601(std::chrono::system_clock::now() + std::chrono::seconds(49)));
  EXPECT_EQ(after.updated_at, before.updated_at);  // a renewal is not a change a client sees
}

TEST_P(Jobs, RenewByAnotherWorkerIsFalseAndChangesNothing) {
  const Id id = running_job();
  const JobRecord before = job(id);
  EXPECT_FALSE(repo_->renew_job_lease(id, "w2", std::chrono::seconds(50)));
  EXPECT_EQ(job(id).lease_expires_at, before.lease_expires_at);
  EXPECT_EQ(job(id).worker, "w1");
}

TEST_P(Jobs, RenewOfAJobThatIsNotRunningIsFalse) {
  const Id finished = running_job();
  repo_->finish_job(finished, "w1", "failed", "", "x", {});
  const Id queued = repo_->create_job(make_job()).id;
  EXPECT_FALSE(repo_->renew_job_lease(queued, "w1", kLease));
  EXPECT_EQ(job(queued).lease_expires_at, "");
  EXPECT_FALSE(repo_->renew_job_lease(finished, "w1", kLease));
  EXPECT_FALSE(repo_->renew_job_lease(999, "w1", kLease));
}

TEST_P(Jobs, RenewAfterExpiryButBeforeTheRequeueKeepsTheJob) {
  repo_->create_job(make_job());
  const Id id = repo_->claim_next_job("w1", kShortLease)->id;
  sleep_past(kShortLease);
  EXPECT_TRUE(repo_->renew_job_lease(id, "w1", kLease));  // nobody took it back yet
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 0);
  EXPECT_EQ(job(id).status, "running");
}

TEST_P(Jobs, ProgressFromAnotherWorkerIsIgnoredAndSaysStop) {
  const Id id = running_job();
  repo_->update_job_progress(id, "w1", 0.3, "mine");
  EXPECT_TRUE(repo_->update_job_progress(id, "w2", 0.9, "not mine"));
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.progress, 0.3);
  EXPECT_EQ(stored.message, "mine");
}

TEST_P(Jobs, FinishByAnotherWorkerIsAConflictNamingTheHolderAndWritesNothing) {
  const Id id = running_job();
  const JobRecord before = job(id);
  EXPECT_STORAGE_ERROR(repo_->finish_job(id, "w2", "succeeded", R"({"x":1})", "", {{"e", random_signal(4, 1, 1)}}),
                       StorageError::Kind::kConflict, "job " + std::to_string(id) + " is running under w1, not w2");
  const JobRecord after = job(id);
  EXPECT_EQ(after.status, "running");
  EXPECT_EQ(after.result_json, "{}");
  EXPECT_EQ(after.updated_at, before.updated_at);
  EXPECT_TRUE(repo_->list_job_signal_names(id).empty());
}

TEST_P(Jobs, AnExpiredLeaseIsRequeuedAndTheStaleWorkersFinishIsRefused) {
  repo_->create_job(make_job());
  const Id id = repo_->claim_next_job("stale", kShortLease)->id;
  repo_->update_job_progress(id, "stale", 0.6, "halfway");
  sleep_past(kShortLease);  // (that a live lease is left alone: RequeueLeavesLiveLeasesAlone)
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 1);
  const JobRecord requeued = job(id);
  EXPECT_EQ(requeued.status, "queued");
  EXPECT_EQ(requeued.worker, "");
  EXPECT_EQ(requeued.started_at, "");
  EXPECT_EQ(requeued.lease_expires_at, "");
  EXPECT_EQ(requeued.progress, 0.0);
  EXPECT_EQ(requeued.message, "re-queued: the lease of worker stale expired");
  EXPECT_EQ(requeued.attempts, 1);
  // The stale worker wakes up: it may neither report nor finish, and writes nothing.
  EXPECT_FALSE(repo_->renew_job_lease(id, "stale", kLease));
  EXPECT_TRUE(repo_->update_job_progress(id, "stale", 0.9, "late"));
  EXPECT_STORAGE_ERROR(repo_->finish_job(id, "stale", "succeeded", R"({"late":true})", "", {{"e", random_signal(4, 1, 1)}}),
                       StorageError::Kind::kConflict, "is queued, not running (not finished by stale)");
  // Another worker claims it; the stale one still cannot finish it.
  const std::optional<JobRecord> again = repo_->claim_next_job("fresh", kLease);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, id);
  EXPECT_EQ(again->attempts, 2);
  EXPECT_STORAGE_ERROR(repo_->finish_job(id, "stale", "succeeded", R"({"late":true})", "", {{"e", random_signal(4, 1, 1)}}),
                       StorageError::Kind::kConflict, "is running under fresh, not stale");
  EXPECT_TRUE(repo_->update_job_progress(id, "stale", 0.9, "late"));
  const JobRecord held = job(id);
  EXPECT_EQ(held.result_json, "{}");
  EXPECT_EQ(held.message, "");
  EXPECT_TRUE(repo_->list_job_signal_names(id).empty());
  repo_->finish_job(id, "fresh", "succeeded", R"({"ok":true})", "", {});
  EXPECT_EQ(job(id).result_json, R"({"ok":true})");
}

TEST_P(Jobs, RequeueLeavesLiveLeasesAlone) {
  const Id live = running_job();
  repo_->create_job(make_job());
  const Id short_lived = repo_->claim_next_job("w2", kShortLease)->id;
  sleep_past(kShortLease);
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 1);
  EXPECT_EQ(job(live).status, "running");
  EXPECT_EQ(job(live).worker, "w1");
  EXPECT_EQ(job(short_lived).status, "queued");
}

TEST_P(Jobs, RequeueAtTheLimitFailsTheJobNamingTheWorker) {
  const Id id = repo_->create_job(make_job()).id;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    ASSERT_EQ(repo_->claim_next_job("w" + std::to_string(attempt), kShortLease)->id, id);
    sleep_past(kShortLease);
    ASSERT_EQ(repo_->requeue_expired_jobs(3), 1);
  }
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.attempts, 3);
  EXPECT_EQ(stored.status, "failed");
  EXPECT_EQ(stored.error, "lease of worker w3 expired after 3 attempts");
  EXPECT_FALSE(stored.finished_at.empty());
  EXPECT_EQ(stored.lease_expires_at, "");
  EXPECT_FALSE(repo_->claim_next_job("w1", kLease));
}

TEST_P(Jobs, RequeueTouchesOnlyExpiredRunningJobsAndCountsThem) {
  const Id done = running_job();
  repo_->finish_job(done, "w1", "succeeded", "{}", "", {});
  const Id a = repo_->create_job(make_job()).id;
  const Id b = repo_->create_job(make_job()).id;
  const Id queued = repo_->create_job(make_job()).id;
  ASSERT_EQ(repo_->claim_next_job("w1", kShortLease)->id, a);
  ASSERT_EQ(repo_->claim_next_job("w2", kShortLease)->id, b);
  const JobRecord queued_before = job(queued);
  sleep_past(kShortLease);
  EXPECT_EQ(repo_->requeue_expired_jobs(1), 2);  // both at the limit: failed
  EXPECT_EQ(job(a).status, "failed");
  EXPECT_EQ(job(b).error, "lease of worker w2 expired after 1 attempts");
  EXPECT_EQ(job(done).status, "succeeded");
  EXPECT_EQ(job(queued).updated_at, queued_before.updated_at);
  EXPECT_EQ(repo_->requeue_expired_jobs(1), 0);
}

TEST_P(Jobs, RequeueCancelsAnExpiredJobWhoseCancelWasRequested) {
  repo_->create_job(make_job());
  const Id id = repo_->claim_next_job("w1", kShortLease)->id;
  repo_->request_job_cancel(id);
  sleep_past(kShortLease);
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 1);
  const JobRecord stored = job(id);
  EXPECT_EQ(stored.status, "cancelled");
  EXPECT_EQ(stored.message, "cancelled (the lease of worker w1 expired)");
  EXPECT_FALSE(stored.finished_at.empty());
  EXPECT_FALSE(repo_->claim_next_job("w1", kLease));
}

TEST_P(Jobs, ARunningJobLeftWithoutALeaseCountsAsExpired) {
  const Id id = running_job();
  {
    RawAccess& raw = database();  // as a build without leases left it
    raw.exec("UPDATE jobs SET lease_expires_at = NULL WHERE id = " + std::to_string(id));
  }
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 1);
  EXPECT_EQ(job(id).status, "queued");
}

TEST_P(Jobs, LeasesSurviveAReopen) {
  const Id id = running_job();
  const std::string lease = job(id).lease_expires_at;
  reopen();  // another daemon opens the database: the job is still held
  EXPECT_EQ(repo_->requeue_expired_jobs(3), 0);
  EXPECT_EQ(job(id).lease_expires_at, lease);
  EXPECT_TRUE(repo_->renew_job_lease(id, "w1", kLease));
}

FFTUNE_ON_EVERY_BACKEND(Jobs);

}  // namespace
}  // namespace fftune::storage::testing
