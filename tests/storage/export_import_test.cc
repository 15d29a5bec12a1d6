// Repository (every backend): export_axis and import_history — an axis's whole history read in one
// snapshot and written into another database keeping ids, stamps, statuses and every signal bit;
// re-import a no-op, a conflict refused with nothing written, id sequences advanced, an
// inconsistent history refused, and the round trip across backends (SQLite ↔ PostgreSQL).
#include <bit>
#include <limits>
#include <map>

#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

// ---- the comparison (written once; every test of this file compares through it) -------------

std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

void expect_same_double(double expected, double actual, const std::string& what) {
  EXPECT_EQ(bits(expected), bits(actual)) << what << ": " << actual << ", expected " << expected;
}

void expect_same_optional(const std::optional<double>& expected, const std::optional<double>& actual,
                          const std::string& what) {
  ASSERT_EQ(expected.has_value(), actual.has_value()) << what;
  if (expected) expect_same_double(*expected, *actual, what);
}

void expect_same_signals(const std::vector<NamedSignal>& expected, const std::vector<NamedSignal>& actual,
                         const std::string& what) {
  ASSERT_EQ(expected.size(), actual.size()) << what << ": signal count";
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(expected[i].name, actual[i].name) << what << ": signal " << i;
    EXPECT_TRUE(bit_exact(expected[i].signal, actual[i].signal)) << what << ": signal " << expected[i].name;
  }
}

void expect_same_stamp(const Stamp& expected, const Stamp& actual, const std::string& what) {
  EXPECT_EQ(expected.created_at, actual.created_at) << what;
  EXPECT_EQ(expected.created_by, actual.created_by) << what;
}

void expect_same(const AxisRecord& e, const AxisRecord& a) {
  const std::string w = "axis " + std::to_string(e.id);
  EXPECT_EQ(e.id, a.id) << w;
  EXPECT_EQ(e.name, a.name) << w;
  EXPECT_EQ(e.preset, a.preset) << w;
  expect_same_double(e.sample_time_s, a.sample_time_s, w + " sample_time_s");
  EXPECT_EQ(e.inputs, a.inputs) << w;
  EXPECT_EQ(e.outputs, a.outputs) << w;
  EXPECT_EQ(e.structure, a.structure) << w;
  EXPECT_EQ(e.definition_json, a.definition_json) << w;
  expect_same_stamp(e.stamp, a.stamp, w);
  EXPECT_EQ(e.updated_at, a.updated_at) << w;
}

void expect_same(const ReferenceRecord& e, const ReferenceRecord& a) {
  const std::string w = "reference " + std::to_string(e.id);
  EXPECT_EQ(e.id, a.id) << w;
  EXPECT_EQ(e.name, a.name) << w;
  EXPECT_EQ(e.kind, a.kind) << w;
  expect_same_double(e.sample_time_s, a.sample_time_s, w + " sample_time_s");
  EXPECT_EQ(e.params_json, a.params_json) << w;
  EXPECT_EQ(e.length, a.length) << w;
  EXPECT_EQ(e.channels, a.channels) << w;
  expect_same_signals(e.signals, a.signals, w);
  expect_same_stamp(e.stamp, a.stamp, w);
}

void expect_same(const TrialRecord& e, const TrialRecord& a) {
  const std::string w = "trial " + std::to_string(e.id);
  EXPECT_EQ(e.id, a.id) << w;
  EXPECT_EQ(e.axis_id, a.axis_id) << w;
  EXPECT_EQ(e.reference_id, a.reference_id) << w;
  EXPECT_EQ(e.source, a.source) << w;
  EXPECT_EQ(e.applied_json, a.applied_json) << w;
  EXPECT_EQ(e.metrics_json, a.metrics_json) << w;
  expect_same_double(e.sample_time_s, a.sample_time_s, w + " sample_time_s");
  EXPECT_EQ(e.length, a.length) << w;
  expect_same_signals(e.signals, a.signals, w);
  expect_same_stamp(e.stamp, a.stamp, w);
}

void expect_same(const IlcSessionHistory& e, const IlcSessionHistory& a) {
  const std::string w = "ILC session " + std::to_string(e.session.id);
  EXPECT_EQ(e.session.id, a.session.id) << w;
  EXPECT_EQ(e.session.axis_id, a.session.axis_id) << w;
  EXPECT_EQ(e.session.reference_id, a.session.reference_id) << w;
  EXPECT_EQ(e.session.stage, a.session.stage) << w;
  EXPECT_EQ(e.session.algorithm, a.session.algorithm) << w;
  EXPECT_EQ(e.session.settings_json, a.session.settings_json) << w;
  EXPECT_EQ(e.session.status, a.session.status) << w;
  EXPECT_EQ(e.session.status_reason, a.session.status_reason) << w;
  EXPECT_EQ(e.session.iteration, a.session.iteration) << w;
  expect_same_stamp(e.session.stamp, a.session.stamp, w);
  EXPECT_EQ(e.session.updated_at, a.session.updated_at) << w;
  ASSERT_EQ(e.iterations.size(), a.iterations.size()) << w;
  for (std::size_t i = 0; i < e.iterations.size(); ++i) {
    EXPECT_EQ(e.iterations[i].iteration, a.iterations[i].iteration) << w;
    EXPECT_EQ(e.iterations[i].trial_id, a.iterations[i].trial_id) << w;
    EXPECT_EQ(e.iterations[i].metrics_json, a.iterations[i].metrics_json) << w;
    EXPECT_EQ(e.iterations[i].created_at, a.iterations[i].created_at) << w;
  }
  ASSERT_EQ(e.signals.size(), a.signals.size()) << w;
  for (std::size_t i = 0; i < e.signals.size(); ++i) {
    EXPECT_EQ(e.signals[i].iteration, a.signals[i].iteration) << w;
    EXPECT_TRUE(bit_exact(e.signals[i].signal, a.signals[i].signal)) << w << " signal " << e.signals[i].iteration;
  }
}

void expect_same(const JobHistory& e, const JobHistory& a) {
  const JobRecord& x = e.job;
  const JobRecord& y = a.job;
  const std::string w = "job " + std::to_string(x.id);
  EXPECT_EQ(x.id, y.id) << w;
  EXPECT_EQ(x.kind, y.kind) << w;
  EXPECT_EQ(x.params_json, y.params_json) << w;
  EXPECT_EQ(x.axis_id, y.axis_id) << w;
  EXPECT_EQ(x.status, y.status) << w;
  expect_same_double(x.progress, y.progress, w + " progress");
  EXPECT_EQ(x.message, y.message) << w;
  EXPECT_EQ(x.error, y.error) << w;
  EXPECT_EQ(x.result_json, y.result_json) << w;
  EXPECT_EQ(x.cancel_requested, y.cancel_requested) << w;
  EXPECT_EQ(x.worker, y.worker) << w;
  EXPECT_EQ(x.attempts, y.attempts) << w;
  expect_same_stamp(x.stamp, y.stamp, w);
  EXPECT_EQ(x.started_at, y.started_at) << w;
  EXPECT_EQ(x.finished_at, y.finished_at) << w;
  EXPECT_EQ(x.updated_at, y.updated_at) << w;
  EXPECT_EQ(x.lease_expires_at, y.lease_expires_at) << w;
  expect_same_signals(e.signals, a.signals, w);
}

void expect_same(const ControllerEvaluationRecord& e, const ControllerEvaluationRecord& a) {
  const std::string w = "evaluation " + std::to_string(e.id);
  EXPECT_EQ(e.id, a.id) << w;
  EXPECT_EQ(e.controller_id, a.controller_id) << w;
  EXPECT_EQ(e.reference_id, a.reference_id) << w;
  EXPECT_EQ(e.trial_id, a.trial_id) << w;
  EXPECT_EQ(e.job_id, a.job_id) << w;
  expect_same_double(e.rms, a.rms, w + " rms");
  expect_same_double(e.max_abs, a.max_abs, w + " max_abs");
  EXPECT_EQ(e.metrics_json, a.metrics_json) << w;
  EXPECT_EQ(e.created_at, a.created_at) << w;
}

void expect_same(const ControllerHistory& e, const ControllerHistory& a) {
  const ControllerRecord& x = e.controller;
  const ControllerRecord& y = a.controller;
  const std::string w = "controller " + std::to_string(x.id);
  EXPECT_EQ(x.id, y.id) << w;
  EXPECT_EQ(x.axis_id, y.axis_id) << w;
  EXPECT_EQ(x.kind, y.kind) << w;
  EXPECT_EQ(x.name, y.name) << w;
  expect_same_double(x.sample_time_s, y.sample_time_s, w + " sample_time_s");
  EXPECT_EQ(x.definition_json, y.definition_json) << w;
  EXPECT_EQ(x.provenance_json, y.provenance_json) << w;
  EXPECT_EQ(x.job_id, y.job_id) << w;
  expect_same_optional(x.fit_error, y.fit_error, w + " fit_error");
  expect_same_optional(x.evaluated_rms, y.evaluated_rms, w + " evaluated_rms");
  EXPECT_EQ(x.evaluation_count, y.evaluation_count) << w;
  expect_same_stamp(x.stamp, y.stamp, w);
  expect_same_signals(e.signals, a.signals, w);
  ASSERT_EQ(e.evaluations.size(), a.evaluations.size()) << w;
  for (std::size_t i = 0; i < e.evaluations.size(); ++i) expect_same(e.evaluations[i], a.evaluations[i]);
}

void expect_same(const TuningSessionHistory& e, const TuningSessionHistory& a) {
  const TuningSessionRecord& x = e.session;
  const TuningSessionRecord& y = a.session;
  const std::string w = "tuning session " + std::to_string(x.id);
  EXPECT_EQ(x.id, y.id) << w;
  EXPECT_EQ(x.axis_id, y.axis_id) << w;
  EXPECT_EQ(x.method, y.method) << w;
  EXPECT_EQ(x.stage, y.stage) << w;
  EXPECT_EQ(x.settings_json, y.settings_json) << w;
  EXPECT_EQ(x.theta_json, y.theta_json) << w;
  EXPECT_EQ(x.status, y.status) << w;
  EXPECT_EQ(x.status_reason, y.status_reason) << w;
  EXPECT_EQ(x.iteration, y.iteration) << w;
  expect_same_stamp(x.stamp, y.stamp, w);
  EXPECT_EQ(x.updated_at, y.updated_at) << w;
  ASSERT_EQ(e.tasks.size(), a.tasks.size()) << w;
  for (std::size_t i = 0; i < e.tasks.size(); ++i) {
    EXPECT_EQ(e.tasks[i].iteration, a.tasks[i].iteration) << w;
    EXPECT_EQ(e.tasks[i].reference_id, a.tasks[i].reference_id) << w;
    EXPECT_EQ(e.tasks[i].trial_id, a.tasks[i].trial_id) << w;
    EXPECT_EQ(e.tasks[i].theta_json, a.tasks[i].theta_json) << w;
    EXPECT_EQ(e.tasks[i].metrics_json, a.tasks[i].metrics_json) << w;
    EXPECT_EQ(e.tasks[i].created_at, a.tasks[i].created_at) << w;
  }
}

template <typename Record>
void expect_same_lists(const std::vector<Record>& expected, const std::vector<Record>& actual, const char* what) {
  ASSERT_EQ(expected.size(), actual.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) expect_same(expected[i], actual[i]);
}

void expect_same_history(const AxisHistory& e, const AxisHistory& a) {
  expect_same(e.axis, a.axis);
  expect_same_lists(e.references, a.references, "references");
  expect_same_lists(e.trials, a.trials, "trials");
  expect_same_lists(e.ilc_sessions, a.ilc_sessions, "ILC sessions");
  expect_same_lists(e.jobs, a.jobs, "jobs");
  expect_same_lists(e.controllers, a.controllers, "controllers");
  expect_same_lists(e.tuning_sessions, a.tuning_sessions, "tuning sessions");
}

// Every table an import writes to.
constexpr const char* kTables[] = {"axes",         "references_",     "reference_signals", "trials",
                                   "trial_signals", "ilc_sessions",   "ilc_iterations",    "ilc_signals",
                                   "jobs",         "job_signals",     "controllers",       "controller_signals",
                                   "controller_evaluations", "tuning_sessions", "tuning_tasks"};

std::map<std::string, std::int64_t> row_counts(RawAccess& database) {
  std::map<std::string, std::int64_t> counts;
  for (const char* table : kTables) counts[table] = database.count(table);
  return counts;
}

// ---- the fixture -------------------------------------------------------------------------------

/// What the fixture stored in the source, by role.
struct Stored {
  Id axis = 0, other_axis = 0;
  Id trial_reference = 0, ilc_reference = 0, evaluation_reference = 0, tuning_reference = 0, unused_reference = 0;
  Id trial = 0, unreferenced_trial = 0, other_axis_trial = 0;
  Id ilc_session = 0, tuning_session = 0;
  Id succeeded_job = 0, queued_job = 0, failed_job = 0, running_job = 0, cancelling_job = 0, other_axis_job = 0;
  Id evaluated_controller = 0, detached_controller = 0, plain_controller = 0;
  Id evaluation = 0, diverged_evaluation = 0, detached_evaluation = 0;
};

class ExportImport : public RepositoryTest {
 protected:
  /// A history with every kind of record and state: trials with and without a reference; an ILC
  /// session two steps in and stopped with a reason; a tuning session one task in; jobs queued,
  /// running (with a lease), succeeded with signals, failed, cancel-requested; controllers with
  /// signals, evaluations (one diverged: +inf), a job; links to another axis's job and trial.
  Stored populate(Repository& repo) {
    Stored s;
    s.axis = repo.create_axis(make_axis("x-stage", "dai-double-mass")).id;
    s.other_axis = repo.create_axis(make_axis("y-stage")).id;
    s.unused_reference = repo.create_reference(make_reference("unused")).id;
    s.trial_reference = repo.create_reference(make_reference("p2p", "fourth_order", 32)).id;
    s.ilc_reference = repo.create_reference(make_reference("star", "star", 32, 2)).id;
    s.evaluation_reference = repo.create_reference(make_reference("triangle", "triangle", 32)).id;
    s.tuning_reference = repo.create_reference(make_reference("tuning", "fourth_order", 32)).id;
    s.trial = repo.create_trial(make_trial(s.axis, s.trial_reference, "lab")).id;
    s.unreferenced_trial = repo.create_trial(make_trial(s.axis, std::nullopt)).id;
    s.other_axis_trial = repo.create_trial(make_trial(s.other_axis, s.trial_reference)).id;

    s.ilc_session = repo.create_ilc_session(make_ilc_session(s.axis, s.ilc_reference)).id;
    for (int i = 0; i < 2; ++i) repo.record_ilc_step(s.ilc_session, make_ilc_step(s.axis, s.ilc_reference, i));
    repo.set_ilc_session_status(s.ilc_session, "stopped", "stopped by \"anna\" after 2 iterations");
    s.tuning_session = repo.create_tuning_session(make_tuning_session(s.axis, "basis")).id;
    repo.record_tuning_step(s.tuning_session, make_tuning_step(s.axis, s.tuning_reference, 0));

    s.succeeded_job = repo.create_job(make_job("ff_fit", s.axis)).id;
    EXPECT_EQ(repo.claim_next_job("w1", kLease)->id, s.succeeded_job);
    repo.update_job_progress(s.succeeded_job, "w1", 0.5, "half way");
    repo.finish_job(s.succeeded_job, "w1", "succeeded", R"({"residual_rms":1.5e-7,"controller_id":1})", "",
                    {{"e", random_signal(40, 1, 71)}, {"u_ff", random_signal(40, 3, 72)}});
    s.failed_job = repo.create_job(make_job("deltaf_search", s.axis)).id;
    EXPECT_EQ(repo.claim_next_job("w2", kLease)->id, s.failed_job);
    repo.finish_job(s.failed_job, "w2", "failed", "", "singular system at d = 3", {});
    s.cancelling_job = repo.create_job(make_job("iv_tuning", s.axis)).id;
    EXPECT_EQ(repo.claim_next_job("w3", kLease)->id, s.cancelling_job);
    EXPECT_EQ(repo.request_job_cancel(s.cancelling_job), CancelOutcome::kRequested);
    s.running_job = repo.create_job(make_job("evaluate", s.axis)).id;
    EXPECT_EQ(repo.claim_next_job("w4", kLease)->id, s.running_job);
    s.queued_job = repo.create_job(make_job("compare", s.axis)).id;
    s.other_axis_job = repo.create_job(make_job("ff_fit", s.other_axis)).id;
    repo.create_job(make_job("simulate"));  // on no axis: not part of the history

    NewController evaluated = make_controller(s.axis, "ilc_signal", 2.5e-7, s.succeeded_job);
    evaluated.signals = {{"u_ff", random_signal(32, 1, 81)}, {"u_ff_y", random_signal(32, 1, 82)}};
    s.evaluated_controller = repo.create_controller(evaluated).id;
    s.evaluation = repo.add_controller_evaluation(make_evaluation(s.evaluated_controller, s.evaluation_reference,
                                                                  1.25e-6, s.trial, s.succeeded_job))
                       .id;
    s.diverged_evaluation =
        repo.add_controller_evaluation(make_evaluation(s.evaluated_controller, s.trial_reference,
                                                       std::numeric_limits<double>::infinity()))
            .id;
    s.detached_controller = repo.create_controller(make_controller(s.axis, "basis", 1e-7, s.other_axis_job)).id;
    s.detached_evaluation = repo.add_controller_evaluation(make_evaluation(s.detached_controller, s.trial_reference,
                                                                           2e-6, s.other_axis_trial, s.other_axis_job))
                                .id;
    s.plain_controller = repo.create_controller(make_controller(s.axis, "zpetc", std::nullopt)).id;
    return s;
  }

  AxisHistory exported(Repository& repo, Id axis) {
    std::optional<AxisHistory> history = repo.export_axis(axis);
    if (!history) throw std::runtime_error("axis " + std::to_string(axis) + " did not export");
    return std::move(*history);
  }

  /// A fresh, empty database of the given backend ("sqlite", "postgresql").
  std::unique_ptr<TestDatabase> fresh_database(const std::string& backend) { return make_test_database(backend); }

  static std::int64_t inserted(const ImportOutcome& o) {
    return o.axes.inserted + o.references.inserted + o.trials.inserted + o.ilc_sessions.inserted + o.jobs.inserted +
           o.controllers.inserted + o.controller_evaluations.inserted + o.tuning_sessions.inserted;
  }
};

// ---- export -------------------------------------------------------------------------------------

TEST_P(ExportImport, ExportReadsTheAxisAndEverythingThatHangsOffIt) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);

  // The independent truth: what the repository's own getters answer for each record.
  expect_same(*repo_->get_axis(s.axis), history.axis);
  std::vector<Id> references;
  for (const ReferenceRecord& r : history.references) {
    references.push_back(r.id);
    expect_same(*repo_->get_reference(r.id, true), r);
  }
  // The references the trials, sessions, tasks and evaluations name; not the unused one.
  EXPECT_EQ(references, (std::vector<Id>{s.trial_reference, s.ilc_reference, s.evaluation_reference,
                                         s.tuning_reference}));
  // Both trials of the axis, the ILC session's two and the tuning task's one; not the other axis's.
  ASSERT_EQ(history.trials.size(), 5U);
  EXPECT_EQ(history.trials[0].id, s.trial);
  EXPECT_EQ(history.trials[1].id, s.unreferenced_trial);
  for (const TrialRecord& t : history.trials) expect_same(*repo_->get_trial(t.id, true), t);

  ASSERT_EQ(history.ilc_sessions.size(), 1U);
  const IlcSessionHistory& session = history.ilc_sessions[0];
  EXPECT_EQ(session.session.status, "stopped");
  EXPECT_EQ(session.session.status_reason, "stopped by \"anna\" after 2 iterations");
  ASSERT_EQ(session.iterations.size(), 2U);
  ASSERT_EQ(session.signals.size(), 3U);  // iterations 0, 1, 2
  for (const IlcSignalRecord& signal : session.signals) {
    EXPECT_TRUE(bit_exact(*repo_->get_ilc_signal(s.ilc_session, signal.iteration), signal.signal));
  }

  std::vector<Id> jobs;
  for (const JobHistory& job : history.jobs) {
    jobs.push_back(job.job.id);
    EXPECT_EQ(job.job.updated_at, repo_->get_job(job.job.id)->updated_at);
  }
  EXPECT_EQ(jobs, (std::vector<Id>{s.succeeded_job, s.failed_job, s.cancelling_job, s.running_job, s.queued_job}));
  const JobHistory& succeeded = history.jobs[0];
  ASSERT_EQ(succeeded.signals.size(), 2U);
  EXPECT_TRUE(bit_exact(*repo_->get_job_signal(s.succeeded_job, "u_ff"), succeeded.signals[1].signal));
  EXPECT_TRUE(history.jobs[2].job.cancel_requested);
  EXPECT_FALSE(history.jobs[3].job.lease_expires_at.empty());
  EXPECT_EQ(history.jobs[3].job.worker, "w4");

  ASSERT_EQ(history.controllers.size(), 3U);
  const ControllerHistory& evaluated = history.controllers[0];
  EXPECT_EQ(evaluated.controller.job_id, s.succeeded_job);
  ASSERT_EQ(evaluated.evaluations.size(), 2U);
  EXPECT_EQ(evaluated.evaluations[1].rms, std::numeric_limits<double>::infinity());
  EXPECT_EQ(evaluated.controller.evaluated_rms, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(bit_exact(*repo_->get_controller_signal(s.evaluated_controller, "u_ff_y"), evaluated.signals[1].signal));

  ASSERT_EQ(history.tuning_sessions.size(), 1U);
  ASSERT_EQ(history.tuning_sessions[0].tasks.size(), 1U);
  EXPECT_EQ(history.tuning_sessions[0].tasks[0].theta_json, tuning_theta(0));
}

TEST_P(ExportImport, ExportCutsTheLinksThatLeaveTheHistory) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const ControllerHistory& detached = history.controllers[1];
  ASSERT_EQ(detached.controller.id, s.detached_controller);
  EXPECT_FALSE(detached.controller.job_id.has_value());
  EXPECT_FALSE(detached.evaluations[0].trial_id.has_value());
  EXPECT_FALSE(detached.evaluations[0].job_id.has_value());
  ASSERT_EQ(history.detached_links.size(), 3U);
  EXPECT_EQ(history.detached_links[0].record, "controller");
  EXPECT_EQ(history.detached_links[0].id, s.detached_controller);
  EXPECT_EQ(history.detached_links[0].field, "job_id");
  EXPECT_EQ(history.detached_links[0].target_id, s.other_axis_job);
  EXPECT_EQ(history.detached_links[1].record, "controller evaluation");
  EXPECT_EQ(history.detached_links[1].field, "trial_id");
  EXPECT_EQ(history.detached_links[1].target_id, s.other_axis_trial);
  EXPECT_EQ(history.detached_links[2].field, "job_id");
  // The source keeps its links.
  EXPECT_EQ(repo_->get_controller(s.detached_controller)->job_id, s.other_axis_job);
}

TEST_P(ExportImport, UnknownAxisExportsNothing) {
  populate(*repo_);
  EXPECT_FALSE(repo_->export_axis(987654).has_value());
}

// ---- import -------------------------------------------------------------------------------------

TEST_P(ExportImport, ImportIntoAFreshDatabaseKeepsEveryRecordAndSignal) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  const ImportOutcome outcome = imported->import_history(history);
  EXPECT_EQ(outcome.axes.inserted, 1);
  EXPECT_EQ(outcome.references.inserted, 4);
  EXPECT_EQ(outcome.trials.inserted, 5);
  EXPECT_EQ(outcome.ilc_sessions.inserted, 1);
  EXPECT_EQ(outcome.jobs.inserted, 5);
  EXPECT_EQ(outcome.controllers.inserted, 3);
  EXPECT_EQ(outcome.controller_evaluations.inserted, 3);
  EXPECT_EQ(outcome.tuning_sessions.inserted, 1);

  expect_same_history(history, exported(*imported, s.axis));
  // Through the ordinary getters too, against the source's.
  expect_same(*repo_->get_trial(s.trial, true), *imported->get_trial(s.trial, true));
  EXPECT_EQ(imported->get_job(s.running_job)->status, "running");
  EXPECT_EQ(imported->get_job(s.running_job)->lease_expires_at, repo_->get_job(s.running_job)->lease_expires_at);
  EXPECT_EQ(imported->list_ilc_iterations(s.ilc_session).size(), 2U);
  EXPECT_TRUE(bit_exact(*repo_->get_ilc_signal(s.ilc_session, 2), *imported->get_ilc_signal(s.ilc_session, 2)));
  EXPECT_EQ(imported->list_controller_evaluations(s.evaluated_controller).size(), 2U);
  // Nothing else: the other axis, the unused reference and the axis-less job stayed behind.
  EXPECT_FALSE(imported->get_axis(s.other_axis).has_value());
  EXPECT_FALSE(imported->get_reference(s.unused_reference, false).has_value());
  EXPECT_EQ(target->raw().count("jobs"), 5);
  EXPECT_EQ(target->raw().count("tokens"), 0);
}

TEST_P(ExportImport, ReimportingIsANoOp) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  imported->import_history(history);
  const auto before = row_counts(target->raw());
  const ImportOutcome again = imported->import_history(history);
  EXPECT_EQ(inserted(again), 0);
  EXPECT_EQ(again.trials.skipped, 5);
  EXPECT_EQ(again.controller_evaluations.skipped, 3);
  EXPECT_EQ(row_counts(target->raw()), before);
  // Importing into the source itself finds everything there.
  EXPECT_EQ(inserted(repo_->import_history(history)), 0);
}

TEST_P(ExportImport, TwoAxesSharingAReferenceImportOneAfterTheOther) {
  const Stored s = populate(*repo_);
  const AxisHistory first = exported(*repo_, s.axis);
  const AxisHistory second = exported(*repo_, s.other_axis);  // its trial shares trial_reference
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  imported->import_history(first);
  const ImportOutcome outcome = imported->import_history(second);
  EXPECT_EQ(outcome.references.skipped, 1);
  EXPECT_EQ(outcome.references.inserted, 0);
  EXPECT_EQ(outcome.trials.inserted, 1);
  expect_same_history(second, exported(*imported, s.other_axis));
}

TEST_P(ExportImport, AConflictIsRefusedAndNothingIsWritten) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  imported->import_history(history);
  const auto before = row_counts(target->raw());

  // A newer export: one trial more (new, written before the controllers), and a controller whose
  // content changed (the last record the import looks at).
  AxisHistory changed = history;
  TrialRecord extra = history.trials[0];
  extra.id = 900;
  changed.trials.push_back(extra);
  changed.controllers[2].controller.name = "renamed";
  try {
    imported->import_history(changed);
    FAIL() << "a conflicting import was accepted";
  } catch (const StorageError& error) {
    EXPECT_EQ(error.kind(), StorageError::Kind::kConflict);
    EXPECT_EQ(std::string(error.what()), "controller " + std::to_string(s.plain_controller) +
                                             " exists in the target with different content (name differs); nothing "
                                             "was imported");
  }
  EXPECT_EQ(row_counts(target->raw()), before);
  EXPECT_FALSE(imported->get_trial(900, false).has_value());

  // A signal that differs in one bit of one sample is a conflict as well.
  AxisHistory flipped = history;
  Eigen::MatrixXd samples = flipped.trials[1].signals[0].signal.samples();
  samples(3, 0) = std::bit_cast<double>(std::bit_cast<std::uint64_t>(samples(3, 0)) ^ 1U);
  flipped.trials[1].signals[0].signal = Signal(samples, flipped.trials[1].signals[0].signal.sample_time_s());
  try {
    imported->import_history(flipped);
    FAIL() << "a trial with a flipped bit was accepted";
  } catch (const StorageError& error) {
    EXPECT_NE(std::string(error.what()).find("trial " + std::to_string(s.unreferenced_trial) +
                                             " exists in the target with different content (signals.e differs)"),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(row_counts(target->raw()), before);
}

TEST_P(ExportImport, CreatesAfterAnImportGetFreshIds) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  {
    const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
    imported->import_history(history);
  }
  const std::unique_ptr<Repository> reopened = target->open(FixedClock().clock());  // as a daemon started later
  const Id axis = reopened->create_axis(make_axis("z")).id;
  EXPECT_GT(axis, s.axis);
  const Id reference = reopened->create_reference(make_reference("new")).id;
  EXPECT_GT(reference, s.tuning_reference);
  const Id trial = reopened->create_trial(make_trial(s.axis, reference)).id;
  EXPECT_GT(trial, history.trials.back().id);
  const Id job = reopened->create_job(make_job("ff_fit", s.axis)).id;
  EXPECT_GT(job, s.queued_job);
  const Id session = reopened->create_ilc_session(make_ilc_session(s.axis, reference)).id;
  EXPECT_GT(session, s.ilc_session);
  const Id tuning = reopened->create_tuning_session(make_tuning_session(s.axis)).id;
  EXPECT_GT(tuning, s.tuning_session);
  const Id controller = reopened->create_controller(make_controller(s.axis)).id;
  EXPECT_GT(controller, s.plain_controller);
  const Id evaluation = reopened->add_controller_evaluation(make_evaluation(controller, reference)).id;
  EXPECT_GT(evaluation, s.detached_evaluation);
  EXPECT_EQ(target->raw().last_id("trials"), std::to_string(trial));
}

TEST_P(ExportImport, AnInconsistentHistoryIsRefusedNamingTheField) {
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(backend());
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  const auto expect_refused = [&](const AxisHistory& bad, const std::string& field) {
    try {
      imported->import_history(bad);
      ADD_FAILURE() << "accepted; expected InvalidArgument(" << field << ")";
    } catch (const InvalidArgument& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
    EXPECT_EQ(target->raw().count("axes"), 0);
  };
  AxisHistory other_axis = history;
  other_axis.trials[0].axis_id = s.other_axis;
  expect_refused(other_axis, "trials[id " + std::to_string(s.trial) + "].axis_id");
  AxisHistory missing_reference = history;
  missing_reference.references.erase(missing_reference.references.begin());
  expect_refused(missing_reference, "trials[id " + std::to_string(s.trial) + "].reference_id");
  AxisHistory missing_trial = history;
  missing_trial.trials.erase(missing_trial.trials.begin());
  expect_refused(missing_trial, "controllers[id " + std::to_string(s.evaluated_controller) + "].evaluations[id " +
                                    std::to_string(s.evaluation) + "].trial_id");
  AxisHistory duplicate = history;
  duplicate.jobs.push_back(duplicate.jobs[0]);
  expect_refused(duplicate, "jobs[id " + std::to_string(s.succeeded_job) + "]");
  AxisHistory short_signal = history;
  short_signal.trials[0].length += 1;
  expect_refused(short_signal, "trials[id " + std::to_string(s.trial) + "].signals.e");
}

TEST_P(ExportImport, RoundTripsAcrossBackends) {
  const std::string other = sqlite() ? "postgresql" : "sqlite";
  if (other == "postgresql" && !test_postgres_url()) GTEST_SKIP() << kPostgresUrlVariable << " is not set";
  const Stored s = populate(*repo_);
  const AxisHistory history = exported(*repo_, s.axis);
  const std::unique_ptr<TestDatabase> target = fresh_database(other);
  const std::unique_ptr<Repository> imported = target->open(FixedClock().clock());
  EXPECT_EQ(inserted(imported->import_history(history)), 23);
  const AxisHistory back = exported(*imported, s.axis);
  expect_same_history(history, back);
  // And back to the first backend: the same history again.
  const std::unique_ptr<TestDatabase> home = fresh_database(backend());
  const std::unique_ptr<Repository> again = home->open(FixedClock().clock());
  EXPECT_EQ(inserted(again->import_history(back)), 23);
  expect_same_history(history, exported(*again, s.axis));
  // Into the source itself: the cut links are known to the first file only (the target never
  // had them), so the second-generation file differs from the source in them and is refused.
  EXPECT_EQ(inserted(repo_->import_history(history)), 0);
  try {
    repo_->import_history(back);
    ADD_FAILURE() << "the links the target never had were taken as equal";
  } catch (const StorageError& error) {
    EXPECT_EQ(std::string(error.what()), "controller " + std::to_string(s.detached_controller) +
                                             " exists in the target with different content (job_id differs); nothing "
                                             "was imported");
  }
}

FFTUNE_ON_EVERY_BACKEND(ExportImport);

}  // namespace
}  // namespace fftune::storage::testing
