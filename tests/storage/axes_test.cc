// Repository (every backend): axes (create, get, list, update, delete).
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Axes : public RepositoryTest {};

TEST_P(Axes, CreateReturnsRecordWithIdAndStamps) {
  repo_ = open([] { return std::string("2026-12-14T20:51:02.123Z"); });
  const AxisRecord axis = repo_->create_axis(make_axis("x", "dai-double-mass"));
  EXPECT_GT(axis.id, 0);
  EXPECT_EQ(axis.name, "x");
  EXPECT_EQ(axis.preset, "dai-double-mass");
  EXPECT_EQ(axis.stamp.created_at, "2026-12-14T20:51:02.123Z");
  EXPECT_EQ(axis.stamp.created_by, "local");
  EXPECT_EQ(axis.updated_at, axis.stamp.created_at);
}

TEST_P(Axes, GetReturnsWhatWasCreatedAfterReopen) {
  NewAxis input = make_axis("y");
  input.sample_time_s = 1.0 / 3.0e4;
  input.inputs = 3;
  input.outputs = 3;
  input.structure = "serial";
  input.definition_json = R"({"name":"ünïcode ✓","quote":"it's"})";
  const AxisRecord created = repo_->create_axis(input);
  reopen();
  const std::optional<AxisRecord> axis = repo_->get_axis(created.id);
  ASSERT_TRUE(axis);
  EXPECT_EQ(axis->id, created.id);
  EXPECT_EQ(axis->name, "y");
  EXPECT_EQ(axis->sample_time_s, input.sample_time_s);  // REAL is binary64: exact
  EXPECT_EQ(axis->inputs, 3);
  EXPECT_EQ(axis->outputs, 3);
  EXPECT_EQ(axis->structure, "serial");
  EXPECT_EQ(axis->definition_json, input.definition_json);
  EXPECT_EQ(axis->stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(axis->stamp.created_by, "local");
  EXPECT_EQ(axis->updated_at, created.updated_at);
}

TEST_P(Axes, GetMissingIsNullopt) { EXPECT_FALSE(repo_->get_axis(42)); }

TEST_P(Axes, ListIsNewestFirstWithTotal) {
  std::vector<Id> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(repo_->create_axis(make_axis("a" + std::to_string(i))).id);
  const Page<AxisRecord> page = repo_->list_axes({});
  EXPECT_EQ(page.total, 5);
  ASSERT_EQ(page.items.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(page.items[i].id, ids[4 - i]);
}

TEST_P(Axes, ListPaginatesWithLimitAndOffset) {
  std::vector<Id> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(repo_->create_axis(make_axis("a" + std::to_string(i))).id);
  AxisQuery query;
  query.limit = 3;
  query.offset = 3;
  const Page<AxisRecord> page = repo_->list_axes(query);
  EXPECT_EQ(page.total, 7);
  ASSERT_EQ(page.items.size(), 3u);
  EXPECT_EQ(page.items[0].id, ids[3]);
  EXPECT_EQ(page.items[2].id, ids[1]);
  query.offset = 6;
  EXPECT_EQ(repo_->list_axes(query).items.size(), 1u);
  query.offset = 100;
  const Page<AxisRecord> past_end = repo_->list_axes(query);
  EXPECT_TRUE(past_end.items.empty());
  EXPECT_EQ(past_end.total, 7);
}

TEST_P(Axes, ListFiltersByExactNameAndPreset) {
  repo_->create_axis(make_axis("x", "feng-piezo"));
  const Id wanted = repo_->create_axis(make_axis("x", "dai-double-mass")).id;
  repo_->create_axis(make_axis("x2", "dai-double-mass"));
  repo_->create_axis(make_axis("X", "dai-double-mass"));
  AxisQuery query;
  query.name = "x";
  EXPECT_EQ(repo_->list_axes(query).total, 2);
  query.preset = "dai-double-mass";
  const Page<AxisRecord> page = repo_->list_axes(query);
  EXPECT_EQ(page.total, 1);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, wanted);
}

TEST_P(Axes, FilterValueIsBoundNotSpliced) {
  repo_->create_axis(make_axis("plain"));
  const Id odd = repo_->create_axis(make_axis("x' OR '1'='1")).id;
  AxisQuery query;
  query.name = "x' OR '1'='1";
  const Page<AxisRecord> page = repo_->list_axes(query);
  EXPECT_EQ(page.total, 1);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, odd);
  query.name = "%";  // no LIKE either
  EXPECT_EQ(repo_->list_axes(query).total, 0);
}

TEST_P(Axes, ListClampsLimitToOneThroughThousand) {
  {
    RawAccess& raw = database();
    raw.exec(
        "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 1005) "
        "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
        "updated_at) SELECT 'bulk', 1e-3, 1, 1, 'parallel', '{}', 't', 'local', 't' FROM n");
  }
  AxisQuery query;
  query.limit = 0;
  EXPECT_EQ(repo_->list_axes(query).items.size(), 1u);
  query.limit = -5;
  EXPECT_EQ(repo_->list_axes(query).items.size(), 1u);
  query.limit = 5000;
  const Page<AxisRecord> page = repo_->list_axes(query);
  EXPECT_EQ(page.items.size(), 1000u);
  EXPECT_EQ(page.total, 1005);
}

TEST_P(Axes, ListTreatsNegativeOffsetAsZero) {
  std::vector<Id> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(repo_->create_axis(make_axis("a" + std::to_string(i))).id);
  AxisQuery query;
  query.limit = 2;
  query.offset = -3;
  const Page<AxisRecord> page = repo_->list_axes(query);
  ASSERT_EQ(page.items.size(), 2u);
  EXPECT_EQ(page.items[0].id, ids[2]);
  EXPECT_EQ(page.items[1].id, ids[1]);
}

TEST_P(Axes, UpdateChangesSetFieldsAndUpdatedAtOnly) {
  const AxisRecord created = repo_->create_axis(make_axis("old"));
  AxisUpdate update;
  update.name = "new";
  update.inputs = 2;
  const std::optional<AxisRecord> updated = repo_->update_axis(created.id, update);
  ASSERT_TRUE(updated);
  EXPECT_EQ(updated->name, "new");
  EXPECT_EQ(updated->inputs, 2);
  EXPECT_EQ(updated->outputs, created.outputs);
  EXPECT_EQ(updated->structure, created.structure);
  EXPECT_EQ(updated->definition_json, created.definition_json);
  EXPECT_EQ(updated->stamp.created_at, created.stamp.created_at);
  EXPECT_GT(updated->updated_at, created.updated_at);  // the fixed clock ticks; ISO 8601 sorts as text
  const std::optional<AxisRecord> stored = repo_->get_axis(created.id);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->name, "new");
  EXPECT_EQ(stored->inputs, 2);
  EXPECT_EQ(stored->updated_at, updated->updated_at);
}

TEST_P(Axes, UpdateWithNoFieldsWritesNothing) {
  const AxisRecord created = repo_->create_axis(make_axis("same"));
  const std::optional<AxisRecord> result = repo_->update_axis(created.id, {});
  ASSERT_TRUE(result);
  EXPECT_EQ(result->updated_at, created.updated_at);
  EXPECT_EQ(repo_->get_axis(created.id)->updated_at, created.updated_at);
}

TEST_P(Axes, UpdateMissingIsNullopt) {
  AxisUpdate update;
  update.name = "ghost";
  EXPECT_FALSE(repo_->update_axis(7, update));
  EXPECT_EQ(repo_->list_axes({}).total, 0);
}

TEST_P(Axes, DeleteMissingIsNotFound) { EXPECT_EQ(repo_->delete_axis(3, false), DeleteOutcome::kNotFound); }

TEST_P(Axes, DeleteWithoutTrialsRemovesTheAxis) {
  const Id id = repo_->create_axis(make_axis("gone")).id;
  EXPECT_EQ(repo_->delete_axis(id, false), DeleteOutcome::kDeleted);
  EXPECT_FALSE(repo_->get_axis(id));
  EXPECT_EQ(repo_->delete_axis(id, false), DeleteOutcome::kNotFound);
}

TEST_P(Axes, DeleteWithoutCascadeRefusesWhileTrialsExist) {
  const Id axis = repo_->create_axis(make_axis("busy")).id;
  const Id trial = repo_->create_trial(make_trial(axis, std::nullopt)).id;
  EXPECT_EQ(repo_->delete_axis(axis, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_axis(axis));
  EXPECT_TRUE(repo_->get_trial(trial, false));
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trial_signals"), 2);
}

TEST_P(Axes, DeleteWithCascadeRemovesTrialsAndTheirSignals) {
  const Id axis = repo_->create_axis(make_axis("busy")).id;
  const Id other = repo_->create_axis(make_axis("other")).id;
  const Id trial = repo_->create_trial(make_trial(axis, std::nullopt)).id;
  repo_->create_trial(make_trial(axis, std::nullopt));
  const Id kept = repo_->create_trial(make_trial(other, std::nullopt)).id;
  EXPECT_EQ(repo_->delete_axis(axis, true), DeleteOutcome::kDeleted);
  EXPECT_FALSE(repo_->get_axis(axis));
  EXPECT_FALSE(repo_->get_trial(trial, false));
  ASSERT_TRUE(repo_->get_trial(kept, true));
  EXPECT_EQ(repo_->get_trial(kept, true)->signals.size(), 2u);
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("trials"), 1);
  EXPECT_EQ(raw.count("trial_signals"), 2);  // only the kept trial's
}

TEST_P(Axes, DeleteWithoutCascadeRefusesWhileAnIlcSessionExists) {
  const Id axis = repo_->create_axis(make_axis("learning")).id;
  const Id reference = repo_->create_reference(make_reference("p2p")).id;
  const Id session = repo_->create_ilc_session(make_ilc_session(axis, reference)).id;
  EXPECT_EQ(repo_->delete_axis(axis, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_axis(axis));
  EXPECT_TRUE(repo_->get_ilc_session(session));
}

TEST_P(Axes, DeleteWithoutCascadeRefusesWhileAJobExists) {
  const Id axis = repo_->create_axis(make_axis("computing")).id;
  const Id job = repo_->create_job(make_job("bode", axis)).id;
  ASSERT_EQ(repo_->request_job_cancel(job), CancelOutcome::kCancelled);  // finished jobs count too
  EXPECT_EQ(repo_->delete_axis(axis, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_job(job));
}

TEST_P(Axes, DeleteWithCascadeRemovesSessionsJobsTrialsAndAllTheirRows) {
  const Id reference = repo_->create_reference(make_reference("p2p")).id;
  const Id axis = repo_->create_axis(make_axis("busy")).id;
  const Id other = repo_->create_axis(make_axis("other")).id;
  // On the axis: a session with two learned iterations, a finished job with a signal, a plain trial.
  const Id session = repo_->create_ilc_session(make_ilc_session(axis, reference)).id;
  repo_->record_ilc_step(session, make_ilc_step(axis, reference, 0));
  repo_->record_ilc_step(session, make_ilc_step(axis, reference, 1));
  const Id job = repo_->create_job(make_job("bode", axis)).id;
  ASSERT_EQ(repo_->claim_next_job("w1", kLease)->id, job);
  repo_->finish_job(job, "w1", "succeeded", "{}", "", {{"magnitude", random_signal(8, 1, 1)}});
  repo_->create_trial(make_trial(axis, std::nullopt));
  // On the other axis: one of each, kept.
  const Id kept_session = repo_->create_ilc_session(make_ilc_session(other, reference)).id;
  const Id kept_trial = repo_->record_ilc_step(kept_session, make_ilc_step(other, reference, 0));
  const Id kept_job = repo_->create_job(make_job("bode", other)).id;

  EXPECT_EQ(repo_->delete_axis(axis, true), DeleteOutcome::kDeleted);
  EXPECT_FALSE(repo_->get_axis(axis));
  EXPECT_FALSE(repo_->get_ilc_session(session));
  EXPECT_FALSE(repo_->get_job(job));
  EXPECT_TRUE(repo_->get_ilc_session(kept_session));
  EXPECT_TRUE(repo_->get_trial(kept_trial, false));
  EXPECT_TRUE(repo_->get_job(kept_job));
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("ilc_sessions"), 1);
  EXPECT_EQ(raw.count("ilc_iterations"), 1);  // the kept session's
  EXPECT_EQ(raw.count("ilc_signals"), 2);     // the kept session's 0 and 1
  EXPECT_EQ(raw.count("jobs"), 1);
  EXPECT_EQ(raw.count("job_signals"), 0);
  EXPECT_EQ(raw.count("trials"), 1);
  EXPECT_EQ(raw.count("trial_signals"), 2);
}

TEST_P(Axes, DeleteOfAnAxisWhoseJobIsRunningTellsTheWorkerToStop) {
  const Id axis = repo_->create_axis(make_axis("busy")).id;
  const Id job = repo_->create_job(make_job("simulate", axis)).id;
  ASSERT_TRUE(repo_->claim_next_job("w1", kLease));
  ASSERT_EQ(repo_->delete_axis(axis, true), DeleteOutcome::kDeleted);
  EXPECT_TRUE(repo_->update_job_progress(job, "w1", 0.5, "still at it"));
  EXPECT_STORAGE_ERROR(repo_->finish_job(job, "w1", "succeeded", "{}", "", {}), StorageError::Kind::kConflict,
                       "does not exist");
}

TEST_P(Axes, IdsAreNotReusedAfterDelete) {
  const Id first = repo_->create_axis(make_axis("a")).id;
  const Id second = repo_->create_axis(make_axis("b")).id;
  ASSERT_EQ(repo_->delete_axis(second, false), DeleteOutcome::kDeleted);
  reopen();
  const Id third = repo_->create_axis(make_axis("c")).id;
  EXPECT_GT(third, second);
  EXPECT_GT(second, first);
}

FFTUNE_ON_EVERY_BACKEND(Axes);

}  // namespace
}  // namespace fftune::storage::testing
