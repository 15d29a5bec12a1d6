// Repository (every backend): candidate controllers (create, get, list and its orders, signals, evaluations,
// conflicts, delete_axis).
#include <limits>

#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Controllers : public RepositoryTest {
 protected:
  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
    axis_ = repo_->create_axis(make_axis("x")).id;
    reference_ = repo_->create_reference(make_reference("p2p")).id;
  }
  ControllerRecord controller(Id id) {
    std::optional<ControllerRecord> record = repo_->get_controller(id);
    if (!record) throw std::runtime_error("controller " + std::to_string(id) + " is missing");
    return *record;
  }
  /// The ids of a page, in order.
  static std::vector<Id> ids(const Page<ControllerRecord>& page) {
    std::vector<Id> result;
    for (const ControllerRecord& record : page.items) result.push_back(record.id);
    return result;
  }
  std::vector<Id> listed(ControllerOrder order, int limit = 50, int offset = 0) {
    ControllerQuery query;
    query.order = order;
    query.limit = limit;
    query.offset = offset;
    return ids(repo_->list_controllers(query));
  }
  /// A job on axis that has run and succeeded.
  Id finished_job(std::optional<Id> axis) {
    const Id job = repo_->create_job(make_job("fit_basis", axis)).id;
    EXPECT_EQ(repo_->claim_next_job("w1", kLease)->id, job);
    repo_->finish_job(job, "w1", "succeeded", "{}", "", {});
    return job;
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

// --- create / get ------------------------------------------------------------------------------

TEST_P(Controllers, CreateReturnsTheRecordStampedAndNotYetEvaluated) {
  const NewController input = make_controller(axis_);
  const ControllerRecord created = repo_->create_controller(input);
  EXPECT_GT(created.id, 0);
  EXPECT_EQ(created.axis_id, axis_);
  EXPECT_EQ(created.kind, "basis");
  EXPECT_EQ(created.name, input.name);
  EXPECT_EQ(created.definition_json, input.definition_json);
  EXPECT_EQ(created.fit_error, input.fit_error);
  EXPECT_FALSE(created.evaluated_rms);
  EXPECT_EQ(created.evaluation_count, 0);
  EXPECT_FALSE(created.stamp.created_at.empty());
  EXPECT_EQ(created.stamp.created_by, "local");
}

TEST_P(Controllers, GetReturnsEveryFieldAfterReopen) {
  const Id job = finished_job(axis_);
  NewController input = make_controller(axis_, "basis+deltaf", 1.0 / 3.0e7, job);
  input.name = "feedforward ✓ it's";
  input.sample_time_s = 1.0 / 3.0e4;
  input.definition_json = R"({"name":"ünïcode","quote":"it's","theta":[1e-300]})";
  input.provenance_json = R"({"job_id":)" + std::to_string(job) + R"(,"trial_ids":[7]})";
  input.created_by = "alice";
  const ControllerRecord created = repo_->create_controller(input);
  reopen();
  const ControllerRecord stored = controller(created.id);
  EXPECT_EQ(stored.id, created.id);
  EXPECT_EQ(stored.axis_id, axis_);
  EXPECT_EQ(stored.kind, "basis+deltaf");
  EXPECT_EQ(stored.name, input.name);
  EXPECT_EQ(stored.sample_time_s, input.sample_time_s);  // REAL is binary64: exact
  EXPECT_EQ(stored.definition_json, input.definition_json);
  EXPECT_EQ(stored.provenance_json, input.provenance_json);
  EXPECT_EQ(stored.job_id, job);
  ASSERT_TRUE(stored.fit_error);
  EXPECT_EQ(*stored.fit_error, 1.0 / 3.0e7);
  EXPECT_FALSE(stored.evaluated_rms);
  EXPECT_EQ(stored.evaluation_count, 0);
  EXPECT_EQ(stored.stamp.created_at, created.stamp.created_at);
  EXPECT_EQ(stored.stamp.created_by, "alice");
}

TEST_P(Controllers, AbsentOptionalFieldsReadBackAbsent) {
  const Id id = repo_->create_controller(make_controller(axis_, "zpetc", std::nullopt, std::nullopt)).id;
  reopen();
  const ControllerRecord stored = controller(id);
  EXPECT_FALSE(stored.job_id);
  EXPECT_FALSE(stored.fit_error);
  EXPECT_FALSE(stored.evaluated_rms);
  EXPECT_TRUE(repo_->list_controller_signal_names(id).empty());
  RawAccess& raw = database();
  EXPECT_EQ(raw.text("SELECT count(*) FROM controllers WHERE job_id IS NULL AND fit_error IS NULL"), "1");
}

TEST_P(Controllers, ZeroFitErrorIsAValueNotAbsent) {
  const Id id = repo_->create_controller(make_controller(axis_, "mdi", 0.0)).id;
  ASSERT_TRUE(controller(id).fit_error);
  EXPECT_EQ(*controller(id).fit_error, 0.0);
}

TEST_P(Controllers, SignalsReadBackInOrderBitExactAfterReopen) {
  NewController input = make_controller(axis_, "ilc_signal", std::nullopt);
  input.signals = {{"u_ff", random_signal(500, 1, 71)},
                   {"b_mimo", random_signal(40, 3, 72, 1e-3)},
                   {"a_empty", random_signal(0, 2, 73)}};
  const Id id = repo_->create_controller(input).id;
  reopen();
  EXPECT_EQ(repo_->list_controller_signal_names(id), (std::vector<std::string>{"u_ff", "b_mimo", "a_empty"}));
  for (const NamedSignal& named : input.signals) {
    const std::optional<Signal> signal = repo_->get_controller_signal(id, named.name);
    ASSERT_TRUE(signal) << named.name;
    EXPECT_TRUE(bit_exact(named.signal, *signal)) << named.name;
  }
  EXPECT_FALSE(repo_->get_controller_signal(id, "U_FF"));
}

TEST_P(Controllers, SignalsBelongToTheirController) {
  NewController first = make_controller(axis_, "ilc_signal");
  first.signals = {{"u_ff", random_signal(8, 1, 1)}};
  NewController second = make_controller(axis_, "ilc_signal");
  second.signals = {{"u_ff", random_signal(8, 1, 2)}};
  const Id a = repo_->create_controller(first).id;
  const Id b = repo_->create_controller(second).id;
  EXPECT_TRUE(bit_exact(first.signals[0].signal, *repo_->get_controller_signal(a, "u_ff")));
  EXPECT_TRUE(bit_exact(second.signals[0].signal, *repo_->get_controller_signal(b, "u_ff")));
}

TEST_P(Controllers, MissingControllerIsNulloptWithNoSignalsOrEvaluations) {
  EXPECT_FALSE(repo_->get_controller(42));
  EXPECT_TRUE(repo_->list_controller_signal_names(42).empty());
  EXPECT_FALSE(repo_->get_controller_signal(42, "u_ff"));
  EXPECT_TRUE(repo_->list_controller_evaluations(42).empty());
}

// --- create: refused writes ------------------------------------------------------------------------

TEST_P(Controllers, MissingAxisIsAConflictNamingTheIdAndWritesNothing) {
  NewController input = make_controller(31);
  input.signals = {{"u_ff", random_signal(8, 1, 1)}};
  EXPECT_STORAGE_ERROR(repo_->create_controller(input), StorageError::Kind::kConflict, "axis 31 does not exist");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 0);
  EXPECT_EQ(raw.count("controller_signals"), 0);
  EXPECT_EQ(raw.last_id("controllers"), "");  // no id taken
}

TEST_P(Controllers, MissingJobIsAConflictNamingTheIdAndWritesNothing) {
  NewController input = make_controller(axis_, "basis", 1e-7, Id{77});
  input.signals = {{"u_ff", random_signal(8, 1, 1)}};
  EXPECT_STORAGE_ERROR(repo_->create_controller(input), StorageError::Kind::kConflict, "job 77 does not exist");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 0);
  EXPECT_EQ(raw.count("controller_signals"), 0);
}

TEST_P(Controllers, TwoSignalsOfOneNameAreInvalidArgumentAndWriteNothing) {
  NewController input = make_controller(axis_, "ilc_signal");
  input.signals = {{"u_ff", random_signal(8, 1, 1)}, {"u_ff", random_signal(8, 1, 2)}};
  expect_invalid_argument([&] { repo_->create_controller(input); }, "signals");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 0);
  EXPECT_EQ(raw.count("controller_signals"), 0);
}

TEST_P(Controllers, InvalidSampleTimeOrFitErrorIsInvalidArgumentAndWritesNothing) {
  for (const double sample_time_s : {0.0, -2e-4, std::numeric_limits<double>::quiet_NaN(),
                                     std::numeric_limits<double>::infinity()}) {
    NewController input = make_controller(axis_);
    input.sample_time_s = sample_time_s;
    expect_invalid_argument([&] { repo_->create_controller(input); }, "sample_time_s");
  }
  for (const double fit_error : {-1e-9, std::numeric_limits<double>::quiet_NaN()}) {
    expect_invalid_argument([&] { repo_->create_controller(make_controller(axis_, "basis", fit_error)); },
                            "fit_error");
  }
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 0);
}

TEST_P(Controllers, FailingSignalInsertWritesNoController) {
  database().refuse("controller_signals", "INSERT", "NEW.name = 'second'");
  NewController input = make_controller(axis_, "ilc_signal");
  input.signals = {{"first", random_signal(8, 1, 1)}, {"second", random_signal(8, 1, 2)}};
  EXPECT_STORAGE_ERROR(repo_->create_controller(input), StorageError::Kind::kConflict, "signal \"second\"");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 0);
  EXPECT_EQ(raw.count("controller_signals"), 0);
}

// --- list ------------------------------------------------------------------------------------------

TEST_P(Controllers, ListIsNewestFirstWithTotal) {
  std::vector<Id> created;
  for (int i = 0; i < 4; ++i) created.push_back(repo_->create_controller(make_controller(axis_)).id);
  const Page<ControllerRecord> page = repo_->list_controllers({});
  EXPECT_EQ(page.total, 4);
  EXPECT_EQ(ids(page), (std::vector<Id>{created[3], created[2], created[1], created[0]}));
  EXPECT_EQ(page.items[0].definition_json, make_controller(axis_).definition_json);
}

TEST_P(Controllers, ListFiltersByAxisKindAndJobCombined) {
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Id job = finished_job(axis_);
  const Id a = repo_->create_controller(make_controller(axis_, "basis", 1e-7, job)).id;
  const Id b = repo_->create_controller(make_controller(axis_, "mdi", 1e-7, job)).id;
  const Id c = repo_->create_controller(make_controller(axis_, "basis")).id;
  const Id d = repo_->create_controller(make_controller(other, "basis")).id;
  ControllerQuery query;
  query.axis_id = axis_;
  EXPECT_EQ(ids(repo_->list_controllers(query)), (std::vector<Id>{c, b, a}));
  query.kind = "basis";
  EXPECT_EQ(ids(repo_->list_controllers(query)), (std::vector<Id>{c, a}));
  query.job_id = job;
  const Page<ControllerRecord> one = repo_->list_controllers(query);
  EXPECT_EQ(ids(one), (std::vector<Id>{a}));
  EXPECT_EQ(one.total, 1);
  ControllerQuery by_kind;
  by_kind.kind = "basis";
  EXPECT_EQ(ids(repo_->list_controllers(by_kind)), (std::vector<Id>{d, c, a}));
  ControllerQuery by_job;
  by_job.job_id = job;
  EXPECT_EQ(ids(repo_->list_controllers(by_job)), (std::vector<Id>{b, a}));
  ControllerQuery nothing;
  nothing.kind = "basis' OR '1'='1";  // bound, not spliced
  EXPECT_EQ(repo_->list_controllers(nothing).total, 0);
}

TEST_P(Controllers, FitErrorOrderIsAscendingWithoutOnesLastAndTiesNewestFirst) {
  const Id none_old = repo_->create_controller(make_controller(axis_, "zpetc", std::nullopt)).id;
  const Id mid_old = repo_->create_controller(make_controller(axis_, "basis", 2e-7)).id;
  const Id best = repo_->create_controller(make_controller(axis_, "basis", 0.0)).id;
  const Id worst = repo_->create_controller(make_controller(axis_, "basis", 5e-3)).id;
  const Id mid_new = repo_->create_controller(make_controller(axis_, "basis", 2e-7)).id;
  const Id none_new = repo_->create_controller(make_controller(axis_, "zmetc", std::nullopt)).id;
  EXPECT_EQ(listed(ControllerOrder::kFitError), (std::vector<Id>{best, mid_new, mid_old, worst, none_new, none_old}));
  EXPECT_EQ(listed(ControllerOrder::kNewest),
            (std::vector<Id>{none_new, mid_new, worst, best, mid_old, none_old}));
}

TEST_P(Controllers, EvaluatedRmsOrderIsAscendingNeverEvaluatedLastAndTiesNewestFirst) {
  const Id never_old = repo_->create_controller(make_controller(axis_)).id;
  const Id tie_old = repo_->create_controller(make_controller(axis_)).id;
  const Id improved = repo_->create_controller(make_controller(axis_)).id;
  const Id tie_new = repo_->create_controller(make_controller(axis_)).id;
  const Id diverged = repo_->create_controller(make_controller(axis_)).id;
  const Id never_new = repo_->create_controller(make_controller(axis_)).id;
  repo_->add_controller_evaluation(make_evaluation(tie_old, reference_, 3e-6));
  repo_->add_controller_evaluation(make_evaluation(improved, reference_, 9e-6));
  repo_->add_controller_evaluation(make_evaluation(improved, reference_, 1e-6));  // the newest counts
  repo_->add_controller_evaluation(make_evaluation(tie_new, reference_, 3e-6));
  repo_->add_controller_evaluation(make_evaluation(diverged, reference_, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(listed(ControllerOrder::kEvaluatedRms),
            (std::vector<Id>{improved, tie_new, tie_old, diverged, never_new, never_old}));
}

TEST_P(Controllers, EveryOrderPaginatesWithoutOverlapAndKeepsTheTotal) {
  // Seven controllers with fit errors and evaluations that repeat, some absent.
  const std::optional<double> fits[] = {3e-7, std::nullopt, 1e-7, 3e-7, std::nullopt, 2e-7, 1e-7};
  for (int i = 0; i < 7; ++i) {
    const Id id = repo_->create_controller(make_controller(axis_, "basis", fits[i])).id;
    if (i % 3 != 0) repo_->add_controller_evaluation(make_evaluation(id, reference_, 1e-6 * (i % 2 + 1)));
  }
  for (const ControllerOrder order : {ControllerOrder::kNewest, ControllerOrder::kFitError,
                                      ControllerOrder::kEvaluatedRms}) {
    const std::vector<Id> whole = listed(order);
    ASSERT_EQ(whole.size(), 7u);
    std::vector<Id> paged;
    for (int offset = 0; offset < 7; offset += 3) {
      ControllerQuery query;
      query.order = order;
      query.limit = 3;
      query.offset = offset;
      const Page<ControllerRecord> page = repo_->list_controllers(query);
      EXPECT_EQ(page.total, 7);
      for (const Id id : ids(page)) paged.push_back(id);
    }
    EXPECT_EQ(paged, whole) << static_cast<int>(order);
  }
  ControllerQuery past_end;
  past_end.offset = 100;
  const Page<ControllerRecord> empty = repo_->list_controllers(past_end);
  EXPECT_TRUE(empty.items.empty());
  EXPECT_EQ(empty.total, 7);
}

TEST_P(Controllers, OrderedListRespectsFiltersAndTotal) {
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Id a = repo_->create_controller(make_controller(axis_, "basis", 4e-7)).id;
  repo_->create_controller(make_controller(other, "basis", 1e-9));
  const Id b = repo_->create_controller(make_controller(axis_, "basis", 2e-7)).id;
  ControllerQuery query;
  query.axis_id = axis_;
  query.order = ControllerOrder::kFitError;
  const Page<ControllerRecord> page = repo_->list_controllers(query);
  EXPECT_EQ(ids(page), (std::vector<Id>{b, a}));
  EXPECT_EQ(page.total, 2);
}

// --- evaluations -----------------------------------------------------------------------------------

TEST_P(Controllers, EvaluationsSetTheNewestRmsCountAndListOldestFirst) {
  const ControllerRecord created = repo_->create_controller(make_controller(axis_));
  const Id trial = repo_->create_trial(make_trial(axis_, reference_)).id;
  const Id job = finished_job(axis_);
  NewControllerEvaluation first = make_evaluation(created.id, reference_, 2e-6, trial, job);
  first.metrics_json = R"({"rms":[2e-6,1e-6],"max":[6e-6,3e-6]})";
  const ControllerEvaluationRecord one = repo_->add_controller_evaluation(first);
  EXPECT_GT(one.id, 0);
  EXPECT_EQ(one.controller_id, created.id);
  EXPECT_GT(one.created_at, created.stamp.created_at);
  EXPECT_EQ(*controller(created.id).evaluated_rms, 2e-6);
  EXPECT_EQ(controller(created.id).evaluation_count, 1);

  const ControllerEvaluationRecord two =
      repo_->add_controller_evaluation(make_evaluation(created.id, reference_, 7e-6));  // worse, but newest
  reopen();
  const ControllerRecord stored = controller(created.id);
  ASSERT_TRUE(stored.evaluated_rms);
  EXPECT_EQ(*stored.evaluated_rms, 7e-6);
  EXPECT_EQ(stored.evaluation_count, 2);
  EXPECT_EQ(stored.fit_error, created.fit_error);  // untouched

  const std::vector<ControllerEvaluationRecord> listed = repo_->list_controller_evaluations(created.id);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0].id, one.id);
  EXPECT_EQ(listed[0].controller_id, created.id);
  EXPECT_EQ(listed[0].reference_id, reference_);
  EXPECT_EQ(listed[0].trial_id, trial);
  EXPECT_EQ(listed[0].job_id, job);
  EXPECT_EQ(listed[0].rms, 2e-6);
  EXPECT_EQ(listed[0].max_abs, 6e-6);
  EXPECT_EQ(listed[0].metrics_json, first.metrics_json);
  EXPECT_EQ(listed[0].created_at, one.created_at);
  EXPECT_EQ(listed[1].id, two.id);
  EXPECT_FALSE(listed[1].trial_id);
  EXPECT_FALSE(listed[1].job_id);
  EXPECT_EQ(listed[1].rms, 7e-6);
}

TEST_P(Controllers, EvaluationsBelongToTheirController) {
  const Id a = repo_->create_controller(make_controller(axis_)).id;
  const Id b = repo_->create_controller(make_controller(axis_)).id;
  repo_->add_controller_evaluation(make_evaluation(a, reference_, 1e-6));
  repo_->add_controller_evaluation(make_evaluation(b, reference_, 2e-6));
  repo_->add_controller_evaluation(make_evaluation(a, reference_, 3e-6));
  ASSERT_EQ(repo_->list_controller_evaluations(a).size(), 2u);
  EXPECT_EQ(repo_->list_controller_evaluations(b).size(), 1u);
  EXPECT_EQ(controller(a).evaluation_count, 2);
  EXPECT_EQ(*controller(a).evaluated_rms, 3e-6);
  EXPECT_EQ(controller(b).evaluation_count, 1);
  EXPECT_EQ(*controller(b).evaluated_rms, 2e-6);
}

// The axis timeline: every controller's evaluations on that axis, oldest first, the newest
// `limit` of them; other axes' evaluations are not in it.
TEST_P(Controllers, AxisEvaluationsAreTheAxisControllersOldestFirstLimitedToTheNewest) {
  const Id other_axis = repo_->create_axis(make_axis("other")).id;
  const Id a = repo_->create_controller(make_controller(axis_)).id;
  const Id b = repo_->create_controller(make_controller(axis_)).id;
  const Id elsewhere = repo_->create_controller(make_controller(other_axis)).id;
  std::vector<Id> on_axis;
  for (int i = 0; i < 5; ++i) {
    on_axis.push_back(repo_->add_controller_evaluation(make_evaluation(i % 2 ? b : a, reference_, 1e-6 * (i + 1))).id);
    repo_->add_controller_evaluation(make_evaluation(elsewhere, reference_, 9e-6));
  }
  const auto all = repo_->list_axis_evaluations(axis_, 100);
  ASSERT_EQ(all.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(all[i].id, on_axis[i]);
    EXPECT_EQ(all[i].rms, 1e-6 * static_cast<double>(i + 1));
  }
  const auto newest = repo_->list_axis_evaluations(axis_, 2);
  ASSERT_EQ(newest.size(), 2u);
  EXPECT_EQ(newest[0].id, on_axis[3]);
  EXPECT_EQ(newest[1].id, on_axis[4]);
  EXPECT_TRUE(repo_->list_axis_evaluations(424242, 10).empty());
  expect_invalid_argument([&] { repo_->list_axis_evaluations(axis_, 0); }, "limit");
}

TEST_P(Controllers, InfiniteRmsOfADivergedRunIsStored) {
  const Id id = repo_->create_controller(make_controller(axis_)).id;
  NewControllerEvaluation diverged = make_evaluation(id, reference_);
  diverged.rms = std::numeric_limits<double>::infinity();
  diverged.max_abs = std::numeric_limits<double>::infinity();
  repo_->add_controller_evaluation(diverged);
  EXPECT_EQ(*controller(id).evaluated_rms, std::numeric_limits<double>::infinity());
  EXPECT_EQ(repo_->list_controller_evaluations(id)[0].max_abs, std::numeric_limits<double>::infinity());
}

TEST_P(Controllers, EvaluationWithNanOrNegativeMetricsIsInvalidArgumentAndWritesNothing) {
  const Id id = repo_->create_controller(make_controller(axis_)).id;
  for (const double bad : {-1e-9, std::numeric_limits<double>::quiet_NaN()}) {
    NewControllerEvaluation rms = make_evaluation(id, reference_);
    rms.rms = bad;
    expect_invalid_argument([&] { repo_->add_controller_evaluation(rms); }, "rms");
    NewControllerEvaluation max_abs = make_evaluation(id, reference_);
    max_abs.max_abs = bad;
    expect_invalid_argument([&] { repo_->add_controller_evaluation(max_abs); }, "max_abs");
  }
  EXPECT_EQ(controller(id).evaluation_count, 0);
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controller_evaluations"), 0);
}

TEST_P(Controllers, EvaluationWithAMissingRecordIsAConflictNamingTheIdAndWritesNothing) {
  const Id id = repo_->create_controller(make_controller(axis_)).id;
  EXPECT_STORAGE_ERROR(repo_->add_controller_evaluation(make_evaluation(404, reference_)),
                       StorageError::Kind::kConflict, "controller 404 does not exist");
  EXPECT_STORAGE_ERROR(repo_->add_controller_evaluation(make_evaluation(id, 505)), StorageError::Kind::kConflict,
                       "reference 505 does not exist");
  EXPECT_STORAGE_ERROR(repo_->add_controller_evaluation(make_evaluation(id, reference_, 1e-6, Id{606})),
                       StorageError::Kind::kConflict, "trial 606 does not exist");
  EXPECT_STORAGE_ERROR(
      repo_->add_controller_evaluation(make_evaluation(id, reference_, 1e-6, std::nullopt, Id{707})),
      StorageError::Kind::kConflict, "job 707 does not exist");
  const ControllerRecord stored = controller(id);
  EXPECT_FALSE(stored.evaluated_rms);
  EXPECT_EQ(stored.evaluation_count, 0);
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controller_evaluations"), 0);
  EXPECT_EQ(raw.last_id("controller_evaluations"), "");
}

TEST_P(Controllers, EvaluationAndTheControllerUpdateAreOneTransaction) {
  const Id id = repo_->create_controller(make_controller(axis_)).id;
  database().refuse("controllers", "UPDATE", "1 = 1");
  EXPECT_STORAGE_ERROR(repo_->add_controller_evaluation(make_evaluation(id, reference_)),
                       StorageError::Kind::kConflict, "refused by test");
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controller_evaluations"), 0);
  EXPECT_EQ(controller(id).evaluation_count, 0);
}

// --- delete_axis -----------------------------------------------------------------------------------

TEST_P(Controllers, DeleteAxisWithoutCascadeRefusesWhileOnlyAControllerExists) {
  const Id id = repo_->create_controller(make_controller(axis_)).id;
  EXPECT_EQ(repo_->delete_axis(axis_, false), DeleteOutcome::kHasDependents);
  EXPECT_TRUE(repo_->get_axis(axis_));
  EXPECT_TRUE(repo_->get_controller(id));
}

TEST_P(Controllers, DeleteAxisWithCascadeRemovesControllersSignalsAndEvaluations) {
  const Id other = repo_->create_axis(make_axis("y")).id;
  NewController on_axis = make_controller(axis_, "ilc_signal", std::nullopt, finished_job(axis_));
  on_axis.signals = {{"u_ff", random_signal(16, 1, 1)}, {"u_ff_raw", random_signal(16, 1, 2)}};
  const Id gone = repo_->create_controller(on_axis).id;
  const Id trial = repo_->create_trial(make_trial(axis_, reference_)).id;
  repo_->add_controller_evaluation(make_evaluation(gone, reference_, 1e-6, trial));
  repo_->add_controller_evaluation(make_evaluation(gone, reference_, 2e-6));
  NewController on_other = make_controller(other, "ilc_signal");
  on_other.signals = {{"u_ff", random_signal(16, 1, 3)}};
  const Id kept = repo_->create_controller(on_other).id;
  repo_->add_controller_evaluation(make_evaluation(kept, reference_, 4e-6));

  EXPECT_EQ(repo_->delete_axis(axis_, true), DeleteOutcome::kDeleted);
  EXPECT_FALSE(repo_->get_axis(axis_));
  EXPECT_FALSE(repo_->get_controller(gone));
  EXPECT_TRUE(repo_->list_controller_signal_names(gone).empty());
  EXPECT_TRUE(repo_->list_controller_evaluations(gone).empty());
  ASSERT_TRUE(repo_->get_controller(kept));
  EXPECT_EQ(repo_->list_controller_evaluations(kept).size(), 1u);
  EXPECT_TRUE(bit_exact(on_other.signals[0].signal, *repo_->get_controller_signal(kept, "u_ff")));
  RawAccess& raw = database();
  EXPECT_EQ(raw.count("controllers"), 1);
  EXPECT_EQ(raw.count("controller_signals"), 1);
  EXPECT_EQ(raw.count("controller_evaluations"), 1);
  EXPECT_EQ(raw.count("jobs"), 0);
  EXPECT_EQ(raw.count("trials"), 0);
}

TEST_P(Controllers, DeletingAnotherAxisWithItsJobAndTrialKeepsTheControllerWithNullLinks) {
  // The controller lives on axis_; the job that fitted it and the trial it was evaluated in belong
  // to another axis, which is deleted with everything on it.
  const Id other = repo_->create_axis(make_axis("y")).id;
  const Id job = finished_job(other);
  const Id trial = repo_->create_trial(make_trial(other, reference_)).id;
  const Id id = repo_->create_controller(make_controller(axis_, "basis", 1e-7, job)).id;
  repo_->add_controller_evaluation(make_evaluation(id, reference_, 2e-6, trial, job));

  ASSERT_EQ(repo_->delete_axis(other, true), DeleteOutcome::kDeleted);
  const ControllerRecord stored = controller(id);
  EXPECT_FALSE(stored.job_id);
  EXPECT_EQ(stored.evaluation_count, 1);
  EXPECT_EQ(*stored.evaluated_rms, 2e-6);
  const std::vector<ControllerEvaluationRecord> evaluations = repo_->list_controller_evaluations(id);
  ASSERT_EQ(evaluations.size(), 1u);
  EXPECT_FALSE(evaluations[0].trial_id);
  EXPECT_FALSE(evaluations[0].job_id);
  EXPECT_EQ(evaluations[0].reference_id, reference_);
  ControllerQuery by_job;
  by_job.job_id = job;
  EXPECT_EQ(repo_->list_controllers(by_job).total, 0);
}

TEST_P(Controllers, StrayDeleteOfAnAxisWithControllersIsRefusedByTheForeignKey) {
  repo_->create_controller(make_controller(axis_));
  EXPECT_NE(database().error_of("DELETE FROM axes WHERE id = " + std::to_string(axis_)).find("foreign key"),
            std::string::npos);
  EXPECT_TRUE(repo_->get_axis(axis_));
}

FFTUNE_ON_EVERY_BACKEND(Controllers);

}  // namespace
}  // namespace fftune::storage::testing
