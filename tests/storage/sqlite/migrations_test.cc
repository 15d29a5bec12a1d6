// Schema migrations of the SQLite backend.
#include "storage/sqlite/migrations.h"

#include "storage/sqlite/database_file.h"
#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

using sqlite::Migration;

class SqliteMigrations : public ::testing::Test {
 protected:
  std::filesystem::path db_path() const { return dir_.path() / "m.db"; }
  std::unique_ptr<sqlite::Connection> connect() {
    return sqlite::open_database_file(db_path().string(), std::chrono::milliseconds(1000));
  }
  TempDir dir_;
  FixedClock clock_;
};

TEST_F(SqliteMigrations, VersionsAreConsecutiveFromOne) {
  const auto migrations = sqlite::sqlite_migrations();
  ASSERT_FALSE(migrations.empty());
  for (std::size_t i = 0; i < migrations.size(); ++i) EXPECT_EQ(migrations[i].version, static_cast<int>(i) + 1);
  EXPECT_EQ(sqlite::latest_sqlite_schema_version(), migrations.back().version);
}

TEST_F(SqliteMigrations, FreshDatabaseReachesTheLatestVersion) {
  const std::unique_ptr<sqlite::Connection> connection = connect();
  const sqlite::MigrationResult result = sqlite::apply_migrations(*connection, clock_.clock());
  EXPECT_EQ(result.from_version, 0);
  EXPECT_EQ(result.to_version, sqlite::latest_sqlite_schema_version());
  RawDb raw(db_path());
  EXPECT_EQ(raw.count("schema_migrations"), static_cast<std::int64_t>(sqlite::sqlite_migrations().size()));
  EXPECT_EQ(raw.text("SELECT applied_at FROM schema_migrations WHERE version = 1"), FixedClock::at(0));
}

TEST_F(SqliteMigrations, FreshDatabaseHasEveryTableAndFilterIndex) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  for (const char* table : {"axes", "references_", "reference_signals", "trials", "trial_signals"}) {
    EXPECT_EQ(raw.text(std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '") + table + "'"),
              "1")
        << table;
  }
  for (const char* column : {"axis_id", "reference_id", "source"}) {
    EXPECT_EQ(raw.text(std::string("SELECT count(*) FROM pragma_index_list('trials') AS l, pragma_index_info(l.name) "
                                   "AS i WHERE i.name = '") +
                       column + "'"),
              "1")
        << column;
  }
}

TEST_F(SqliteMigrations, ForeignKeysOfTrialsAndSignalsAreDeclared) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT \"table\" FROM pragma_foreign_key_list('trials') WHERE \"from\" = 'axis_id'"), "axes");
  EXPECT_EQ(raw.text("SELECT \"table\" FROM pragma_foreign_key_list('trials') WHERE \"from\" = 'reference_id'"),
            "references_");
  EXPECT_EQ(raw.text("SELECT on_delete FROM pragma_foreign_key_list('trial_signals')"), "CASCADE");
  EXPECT_EQ(raw.text("SELECT on_delete FROM pragma_foreign_key_list('reference_signals')"), "CASCADE");
}

TEST_F(SqliteMigrations, FreshDatabaseHasTheIlcAndJobTablesAndIndexes) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  for (const char* table : {"ilc_sessions", "ilc_iterations", "ilc_signals", "jobs", "job_signals"}) {
    EXPECT_EQ(raw.text(std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '") + table + "'"),
              "1")
        << table;
  }
  const auto indexed = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT count(*) FROM pragma_index_list('" + table + "') AS l, pragma_index_info(l.name) AS i " +
                    "WHERE i.name = '" + column + "'");
  };
  EXPECT_EQ(indexed("ilc_sessions", "axis_id"), "1");
  EXPECT_EQ(indexed("ilc_sessions", "status"), "1");
  EXPECT_EQ(indexed("jobs", "status"), "1");
  EXPECT_EQ(indexed("jobs", "kind"), "1");
  EXPECT_EQ(indexed("jobs", "axis_id"), "1");
  EXPECT_EQ(indexed("ilc_iterations", "trial_id"), "1");
  // UNIQUE(session_id, iteration) and UNIQUE(job_id, name).
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_index_list('ilc_iterations') WHERE \"unique\" = 1"), "1");
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_index_list('ilc_signals') WHERE \"unique\" = 1"), "1");
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_index_list('job_signals') WHERE \"unique\" = 1"), "1");
}

TEST_F(SqliteMigrations, ForeignKeysOfTheIlcAndJobTablesAreDeclared) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  const auto fk = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT \"table\" || ' ' || on_delete FROM pragma_foreign_key_list('" + table +
                    "') WHERE \"from\" = '" + column + "'");
  };
  EXPECT_EQ(fk("ilc_sessions", "axis_id"), "axes NO ACTION");
  EXPECT_EQ(fk("ilc_sessions", "reference_id"), "references_ NO ACTION");
  EXPECT_EQ(fk("ilc_iterations", "session_id"), "ilc_sessions CASCADE");
  EXPECT_EQ(fk("ilc_iterations", "trial_id"), "trials NO ACTION");
  EXPECT_EQ(fk("ilc_signals", "session_id"), "ilc_sessions CASCADE");
  EXPECT_EQ(fk("jobs", "axis_id"), "axes NO ACTION");
  EXPECT_EQ(fk("job_signals", "job_id"), "jobs CASCADE");
}

TEST_F(SqliteMigrations, VersionOneDatabaseWithRowsMigratesToTheLatestVersionKeepingThem) {
  // A database as the previous release left it: migration 1 only, with an axis and a trial.
  sqlite::apply_migrations(*connect(), clock_.clock(), sqlite::sqlite_migrations().first(1));
  {
    RawDb raw(db_path());
    raw.exec(
        "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
        "updated_at) VALUES ('old', 2e-4, 1, 1, 'parallel', '{}', 't0', 'local', 't0');"
        "INSERT INTO trials (axis_id, source, applied_json, metrics_json, sample_time_s, length, created_at, "
        "created_by) VALUES (1, 'lab', '{}', '{}', 2e-4, 0, 't1', 'local')");
  }
  sqlite::SqliteRepository repo(db_path().string(), sqlite::SqliteOptions{clock_.clock()});
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
  const std::optional<AxisRecord> axis = repo.get_axis(1);
  ASSERT_TRUE(axis);
  EXPECT_EQ(axis->name, "old");
  EXPECT_EQ(repo.list_trials({}).total, 1);
  // The new tables work with the old rows.
  const Id reference = repo.create_reference(make_reference("p2p")).id;
  const Id session = repo.create_ilc_session(make_ilc_session(axis->id, reference)).id;
  EXPECT_EQ(repo.get_ilc_session(session)->axis_id, axis->id);
  EXPECT_EQ(repo.create_job(make_job("bode", axis->id)).status, "queued");
  EXPECT_EQ(repo.delete_axis(axis->id, false), DeleteOutcome::kHasDependents);
  EXPECT_EQ(repo.delete_axis(axis->id, true), DeleteOutcome::kDeleted);
}

TEST_F(SqliteMigrations, FreshDatabaseHasTheControllerTablesIndexesAndForeignKeys) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  for (const char* table : {"controllers", "controller_signals", "controller_evaluations"}) {
    const std::string query = std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '") +
                              table + "'";
    EXPECT_EQ(raw.text(query), "1") << table;
  }
  const auto indexed = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT count(*) FROM pragma_index_list('" + table + "') AS l, pragma_index_info(l.name) AS i " +
                    "WHERE i.name = '" + column + "' AND l.\"unique\" = 0");
  };
  for (const char* column : {"axis_id", "kind", "job_id"}) EXPECT_EQ(indexed("controllers", column), "1") << column;
  for (const char* column : {"controller_id", "reference_id", "trial_id", "job_id"}) {
    EXPECT_EQ(indexed("controller_evaluations", column), "1") << column;
  }
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_index_list('controller_signals') WHERE \"unique\" = 1"), "1");
  const auto fk = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT \"table\" || ' ' || on_delete FROM pragma_foreign_key_list('" + table +
                    "') WHERE \"from\" = '" + column + "'");
  };
  EXPECT_EQ(fk("controllers", "axis_id"), "axes NO ACTION");
  EXPECT_EQ(fk("controllers", "job_id"), "jobs SET NULL");
  EXPECT_EQ(fk("controller_signals", "controller_id"), "controllers CASCADE");
  EXPECT_EQ(fk("controller_evaluations", "controller_id"), "controllers CASCADE");
  EXPECT_EQ(fk("controller_evaluations", "reference_id"), "references_ NO ACTION");
  EXPECT_EQ(fk("controller_evaluations", "trial_id"), "trials SET NULL");
  EXPECT_EQ(fk("controller_evaluations", "job_id"), "jobs SET NULL");
}

TEST_F(SqliteMigrations, ControllerChecksRefuseInconsistentRows) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  raw.exec(
      "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
      "updated_at) VALUES ('x', 2e-4, 1, 1, 'parallel', '{}', 't0', 'local', 't0')");
  const std::string insert =
      "INSERT INTO controllers (axis_id, kind, name, sample_time_s, definition_json, provenance_json, fit_error, "
      "evaluated_rms, evaluation_count, created_at, created_by) VALUES (1, 'basis', 'c', ";
  raw.exec(insert + "2e-4, '{}', '{}', NULL, NULL, 0, 't', 'local')");  // the consistent row
  for (const char* bad : {"0, '{}', '{}', NULL, NULL, 0, 't', 'local')",       // sample time 0
                          "2e-4, '{}', '{}', -1, NULL, 0, 't', 'local')",      // negative fit error
                          "2e-4, '{}', '{}', NULL, 1e-6, 0, 't', 'local')",    // evaluated, count 0
                          "2e-4, '{}', '{}', NULL, NULL, 2, 't', 'local')",    // count without rms
                          "2e-4, '{}', '{}', NULL, -1e-6, 1, 't', 'local')"})  // negative rms
  {
    EXPECT_THROW(raw.exec(insert + bad), std::runtime_error) << bad;
  }
  EXPECT_EQ(raw.count("controllers"), 1);
}

TEST_F(SqliteMigrations, VersionTwoDatabaseWithRowsMigratesToTheLatestVersionKeepingThem) {
  // A database as the previous release left it: migrations 1 and 2, with an axis, a trial, a
  // finished job with a result signal and an ILC session with its signal 0.
  sqlite::apply_migrations(*connect(), clock_.clock(), sqlite::sqlite_migrations().first(2));
  {
    RawDb raw(db_path());
    raw.exec(
        "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
        "updated_at) VALUES ('old', 2e-4, 1, 1, 'parallel', '{}', 't0', 'local', 't0');"
        "INSERT INTO references_ (name, kind, sample_time_s, params_json, length, channels, created_at, created_by) "
        "VALUES ('p2p', 'samples', 2e-4, '{}', 0, 0, 't1', 'local');"
        "INSERT INTO trials (axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
        "created_at, created_by) VALUES (1, 1, 'lab', '{}', '{}', 2e-4, 0, 't2', 'local');"
        "INSERT INTO jobs (kind, params_json, axis_id, status, progress, result_json, created_at, created_by, "
        "updated_at) VALUES ('fit_basis', '{}', 1, 'succeeded', 1, '{\"ok\":true}', 't3', 'local', 't3');"
        "INSERT INTO job_signals (job_id, name, channels, length, sample_time_s, data) "
        "VALUES (1, 'e', 1, 0, 2e-4, zeroblob(0));"
        "INSERT INTO ilc_sessions (axis_id, reference_id, stage, algorithm, settings_json, status, created_at, "
        "created_by, updated_at) VALUES (1, 1, 'sim', 'noilc', '{}', 'waiting_for_trial', 't4', 'local', 't4');"
        "INSERT INTO ilc_signals (session_id, iteration, channels, length, sample_time_s, data) "
        "VALUES (1, 0, 1, 0, 2e-4, zeroblob(0))");
  }
  sqlite::SqliteRepository repo(db_path().string(), sqlite::SqliteOptions{clock_.clock()});
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
  ASSERT_TRUE(repo.get_axis(1));
  EXPECT_EQ(repo.get_axis(1)->name, "old");
  EXPECT_EQ(repo.get_reference(1, false)->name, "p2p");
  EXPECT_EQ(repo.list_trials({}).total, 1);
  ASSERT_TRUE(repo.get_job(1));
  EXPECT_EQ(repo.get_job(1)->result_json, R"({"ok":true})");
  EXPECT_EQ(repo.list_job_signal_names(1), std::vector<std::string>{"e"});
  EXPECT_EQ(repo.get_ilc_session(1)->algorithm, "noilc");
  ASSERT_TRUE(repo.get_ilc_signal(1, 0));
  // The new tables work with the old rows: a controller fitted by the old job, evaluated in the
  // old trial on the old reference.
  const Id controller = repo.create_controller(make_controller(1, "basis", 1e-7, Id{1})).id;
  repo.add_controller_evaluation(make_evaluation(controller, 1, 2e-6, Id{1}, Id{1}));
  EXPECT_EQ(repo.get_controller(controller)->evaluation_count, 1);
  EXPECT_EQ(repo.delete_axis(1, false), DeleteOutcome::kHasDependents);
  EXPECT_EQ(repo.delete_axis(1, true), DeleteOutcome::kDeleted);
  RawDb raw(db_path());
  EXPECT_EQ(raw.count("controllers"), 0);
  EXPECT_EQ(raw.count("controller_evaluations"), 0);
}

TEST_F(SqliteMigrations, FreshDatabaseHasTheTuningTablesIndexesAndForeignKeys) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  for (const char* table : {"tuning_sessions", "tuning_tasks"}) {
    const std::string query = std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = '") +
                              table + "'";
    EXPECT_EQ(raw.text(query), "1") << table;
  }
  const auto indexed = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT count(*) FROM pragma_index_list('" + table + "') AS l, pragma_index_info(l.name) AS i " +
                    "WHERE i.name = '" + column + "' AND l.\"unique\" = 0");
  };
  EXPECT_EQ(indexed("tuning_sessions", "axis_id"), "1");
  EXPECT_EQ(indexed("tuning_sessions", "status"), "1");
  EXPECT_EQ(indexed("tuning_tasks", "reference_id"), "1");
  EXPECT_EQ(indexed("tuning_tasks", "trial_id"), "1");
  // UNIQUE(session_id, iteration), which also serves the list by session.
  EXPECT_EQ(raw.text("SELECT group_concat(i.name, ',') FROM pragma_index_list('tuning_tasks') AS l, "
                     "pragma_index_info(l.name) AS i WHERE l.\"unique\" = 1"),
            "session_id,iteration");
  const auto fk = [&raw](const std::string& table, const std::string& column) {
    return raw.text("SELECT \"table\" || ' ' || on_delete FROM pragma_foreign_key_list('" + table +
                    "') WHERE \"from\" = '" + column + "'");
  };
  EXPECT_EQ(fk("tuning_sessions", "axis_id"), "axes NO ACTION");
  EXPECT_EQ(fk("tuning_tasks", "session_id"), "tuning_sessions CASCADE");
  EXPECT_EQ(fk("tuning_tasks", "reference_id"), "references_ NO ACTION");
  EXPECT_EQ(fk("tuning_tasks", "trial_id"), "trials NO ACTION");
}

TEST_F(SqliteMigrations, TuningChecksRefuseInconsistentRows) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  RawDb raw(db_path());
  raw.exec(
      "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
      "updated_at) VALUES ('x', 2e-4, 1, 1, 'parallel', '{}', 't0', 'local', 't0');"
      "INSERT INTO references_ (name, kind, sample_time_s, params_json, length, channels, created_at, created_by) "
      "VALUES ('p2p', 'samples', 2e-4, '{}', 0, 0, 't1', 'local');"
      "INSERT INTO trials (axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
      "created_at, created_by) VALUES (1, 1, 'sim', '{}', '{}', 2e-4, 0, 't2', 'local')");
  const std::string session =
      "INSERT INTO tuning_sessions (axis_id, method, stage, settings_json, theta_json, status, iteration, created_at, "
      "created_by, updated_at) VALUES (1, ";
  raw.exec(session + "'iv', 'sim', '{}', '[]', 'waiting_for_trial', 0, 't', 'local', 't')");  // the consistent row
  for (const char* bad : {"'ilc', 'sim', '{}', '[]', 'waiting_for_trial', 0, 't', 'local', 't')",   // method
                          "'iv', 'virtual', '{}', '[]', 'waiting_for_trial', 0, 't', 'local', 't')", // stage
                          "'iv', 'sim', '{}', '[]', 'waiting_for_trial', -1, 't', 'local', 't')"})   // iteration
  {
    EXPECT_THROW(raw.exec(session + bad), std::runtime_error) << bad;
  }
  EXPECT_EQ(raw.count("tuning_sessions"), 1);
  const std::string task =
      "INSERT INTO tuning_tasks (session_id, iteration, reference_id, trial_id, theta_json, metrics_json, created_at) "
      "VALUES (1, ";
  raw.exec(task + "0, 1, 1, '[]', '{}', 't')");
  EXPECT_THROW(raw.exec(task + "0, 1, 1, '[]', '{}', 't')"), std::runtime_error);   // a second task 0
  EXPECT_THROW(raw.exec(task + "-1, 1, 1, '[]', '{}', 't')"), std::runtime_error);  // negative iteration
  EXPECT_EQ(raw.count("tuning_tasks"), 1);
}

TEST_F(SqliteMigrations, VersionThreeDatabaseWithRowsMigratesToTheLatestVersionKeepingThem) {
  // A database as the previous release left it: migrations 1 to 3, with an axis, a reference, a
  // trial, an ILC session at iteration 1 (learned from the trial) and a controller evaluated in the
  // trial.
  sqlite::apply_migrations(*connect(), clock_.clock(), sqlite::sqlite_migrations().first(3));
  {
    RawDb raw(db_path());
    raw.exec(
        "INSERT INTO axes (name, sample_time_s, inputs, outputs, structure, definition_json, created_at, created_by, "
        "updated_at) VALUES ('old', 2e-4, 1, 1, 'parallel', '{}', 't0', 'local', 't0');"
        "INSERT INTO references_ (name, kind, sample_time_s, params_json, length, channels, created_at, created_by) "
        "VALUES ('p2p', 'samples', 2e-4, '{}', 0, 0, 't1', 'local');"
        "INSERT INTO trials (axis_id, reference_id, source, applied_json, metrics_json, sample_time_s, length, "
        "created_at, created_by) VALUES (1, 1, 'lab', '{}', '{}', 2e-4, 0, 't2', 'local');"
        "INSERT INTO ilc_sessions (axis_id, reference_id, stage, algorithm, settings_json, status, iteration, "
        "created_at, created_by, updated_at) VALUES (1, 1, 'lab', 'noilc', '{}', 'running', 1, 't3', 'local', 't3');"
        "INSERT INTO ilc_iterations (session_id, iteration, trial_id, metrics_json, created_at) "
        "VALUES (1, 0, 1, '{}', 't3');"
        "INSERT INTO controllers (axis_id, kind, name, sample_time_s, definition_json, provenance_json, "
        "evaluated_rms, evaluation_count, created_at, created_by) "
        "VALUES (1, 'basis', 'old fit', 2e-4, '{}', '{}', 2e-6, 1, 't4', 'local');"
        "INSERT INTO controller_evaluations (controller_id, reference_id, trial_id, rms, max_abs, metrics_json, "
        "created_at) VALUES (1, 1, 1, 2e-6, 6e-6, '{}', 't4')");
  }
  sqlite::SqliteRepository repo(db_path().string(), sqlite::SqliteOptions{clock_.clock()});
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
  ASSERT_TRUE(repo.get_axis(1));
  EXPECT_EQ(repo.get_axis(1)->name, "old");
  EXPECT_EQ(repo.get_reference(1, false)->name, "p2p");
  EXPECT_EQ(repo.get_trial(1, false)->source, "lab");
  EXPECT_EQ(repo.get_ilc_session(1)->iteration, 1);
  EXPECT_EQ(repo.list_ilc_iterations(1).size(), 1u);
  EXPECT_EQ(repo.get_controller(1)->name, "old fit");
  EXPECT_EQ(repo.list_controller_evaluations(1).size(), 1u);
  // The new tables work with the old rows: a tuning session on the old axis, a task on the old
  // reference.
  const Id session = repo.create_tuning_session(make_tuning_session(1, "basis", "lab")).id;
  const Id trial = repo.record_tuning_step(session, make_tuning_step(1, Id{1}, 0));
  EXPECT_GT(trial, 1);
  EXPECT_EQ(repo.list_tuning_tasks(session).at(0).reference_id, 1);
  EXPECT_EQ(repo.delete_axis(1, false), DeleteOutcome::kHasDependents);
  EXPECT_EQ(repo.delete_axis(1, true), DeleteOutcome::kDeleted);
  RawDb raw(db_path());
  for (const char* table : {"axes", "trials", "ilc_sessions", "ilc_iterations", "controllers",
                            "controller_evaluations", "tuning_sessions", "tuning_tasks"}) {
    EXPECT_EQ(raw.count(table), 0) << table;
  }
  EXPECT_EQ(raw.count("references_"), 1);
}

TEST_F(SqliteMigrations, VersionFourDatabaseWithJobsMigratesToLeasesAndTokensKeepingThem) {
  // A database as the previous release left it: migrations 1 to 4, with a queued job, a job left
  // running by a daemon that died, and a finished one.
  sqlite::apply_migrations(*connect(), clock_.clock(), sqlite::sqlite_migrations().first(4));
  {
    RawDb raw(db_path());
    raw.exec(
        "INSERT INTO jobs (kind, params_json, status, created_at, created_by, updated_at) "
        "VALUES ('bode', '{}', 'queued', 't0', 'local', 't0');"
        "INSERT INTO jobs (kind, params_json, status, worker, attempts, started_at, created_at, created_by, "
        "updated_at) VALUES ('fit', '{}', 'running', 'fftuned-7/0', 1, 't1', 't1', 'local', 't1');"
        "INSERT INTO jobs (kind, params_json, status, progress, result_json, finished_at, created_at, created_by, "
        "updated_at) VALUES ('fit', '{}', 'succeeded', 1, '{\"ok\":1}', 't2', 't2', 'local', 't2')");
  }
  sqlite::SqliteRepository repo(db_path().string(), sqlite::SqliteOptions{clock_.clock()});
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
  EXPECT_GE(repo.schema_version(), 6);
  EXPECT_EQ(repo.get_job(1)->status, "queued");
  EXPECT_EQ(repo.get_job(2)->worker, "fftuned-7/0");
  EXPECT_EQ(repo.get_job(2)->lease_expires_at, "");
  EXPECT_EQ(repo.get_job(3)->result_json, R"({"ok":1})");
  // The job left running without a lease is taken back like an expired one.
  EXPECT_EQ(repo.requeue_expired_jobs(3), 1);
  EXPECT_EQ(repo.get_job(2)->status, "queued");
  EXPECT_EQ(repo.get_job(2)->attempts, 1);
  const std::optional<JobRecord> claimed = repo.claim_next_job("new", std::chrono::seconds(30));
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, 1);
  EXPECT_NE(claimed->lease_expires_at, "");
  NewToken token{"k1", "alice", "read", "aa", "bb", "", "admin"};
  EXPECT_EQ(repo.create_token(token).key_id, "k1");
  EXPECT_EQ(repo.list_tokens().size(), 1u);
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_index_list('tokens') WHERE \"unique\" = 1"), "1");
}

TEST_F(SqliteMigrations, StrayDeleteOfATrialOfAnIlcIterationIsRefused) {
  sqlite::SqliteRepository repo(db_path().string(), sqlite::SqliteOptions{clock_.clock()});
  const Id axis = repo.create_axis(make_axis("x")).id;
  const Id reference = repo.create_reference(make_reference("p2p")).id;
  const Id session = repo.create_ilc_session(make_ilc_session(axis, reference)).id;
  const Id trial = repo.record_ilc_step(session, make_ilc_step(axis, reference, 0));
  auto connection = connect();  // foreign keys on, like the repository's
  EXPECT_STORAGE_ERROR(connection->exec(("DELETE FROM trials WHERE id = " + std::to_string(trial)).c_str()),
                       StorageError::Kind::kConflict, "FOREIGN KEY");
}

TEST_F(SqliteMigrations, ReopeningAppliesNothingNew) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  const sqlite::MigrationResult again = sqlite::apply_migrations(*connect(), clock_.clock());
  EXPECT_EQ(again.from_version, sqlite::latest_sqlite_schema_version());
  EXPECT_EQ(again.to_version, again.from_version);
  RawDb raw(db_path());
  EXPECT_EQ(raw.count("schema_migrations"), static_cast<std::int64_t>(sqlite::sqlite_migrations().size()));
  EXPECT_EQ(raw.text("SELECT max(applied_at) FROM schema_migrations"),
            FixedClock::at(static_cast<int>(sqlite::sqlite_migrations().size()) - 1));
}

TEST_F(SqliteMigrations, RepositoryReportsTheSchemaVersion) {
  sqlite::SqliteRepository repo(db_path().string());
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
}

TEST_F(SqliteMigrations, MigrateSqliteCreatesDirectoriesAndIsIdempotent) {
  const std::string path = (dir_.path() / "var" / "deep" / "fftune.db").string();
  EXPECT_EQ(sqlite::migrate_sqlite(path), sqlite::latest_sqlite_schema_version());
  EXPECT_EQ(sqlite::migrate_sqlite(path), sqlite::latest_sqlite_schema_version());
  RawDb raw(path);
  EXPECT_EQ(raw.count("schema_migrations"), static_cast<std::int64_t>(sqlite::sqlite_migrations().size()));
}

TEST_F(SqliteMigrations, LaterMigrationsApplyOnTopOfEarlierOnes) {
  const Migration v1[] = {{1, "one", "CREATE TABLE a (x INTEGER)"}};
  const Migration v2[] = {{1, "one", "CREATE TABLE a (x INTEGER)"}, {2, "two", "ALTER TABLE a ADD COLUMN y TEXT"}};
  EXPECT_EQ(sqlite::apply_migrations(*connect(), clock_.clock(), v1).to_version, 1);
  const sqlite::MigrationResult result = sqlite::apply_migrations(*connect(), clock_.clock(), v2);
  EXPECT_EQ(result.from_version, 1);
  EXPECT_EQ(result.to_version, 2);
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT count(*) FROM pragma_table_info('a') WHERE name = 'y'"), "1");
}

TEST_F(SqliteMigrations, FailingMigrationIsRolledBackAndEarlierOnesStay) {
  const Migration list[] = {{1, "one", "CREATE TABLE a (x INTEGER)"},
                            {2, "broken", "CREATE TABLE b (x INTEGER); INSERT INTO no_such_table VALUES (1)"}};
  EXPECT_STORAGE_ERROR(sqlite::apply_migrations(*connect(), clock_.clock(), list), StorageError::Kind::kInternal,
                       "no_such_table");
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("SELECT max(version) FROM schema_migrations"), "1");
  EXPECT_EQ(raw.text("SELECT count(*) FROM sqlite_schema WHERE name = 'b'"), "0");
  EXPECT_EQ(raw.text("SELECT count(*) FROM sqlite_schema WHERE name = 'a'"), "1");
}

TEST_F(SqliteMigrations, DatabaseNewerThanTheCodeIsRefused) {
  sqlite::apply_migrations(*connect(), clock_.clock());
  {
    RawDb raw(db_path());
    raw.exec("INSERT INTO schema_migrations VALUES (999, 'future')");
  }
  EXPECT_STORAGE_ERROR(sqlite::SqliteRepository(db_path().string()), StorageError::Kind::kUnavailable,
                       "schema version 999");
}

TEST_F(SqliteMigrations, OutOfOrderListIsRejected) {
  const Migration list[] = {{2, "two", "SELECT 1"}};
  EXPECT_THROW(sqlite::apply_migrations(*connect(), clock_.clock(), list), std::invalid_argument);
}

}  // namespace
}  // namespace fftune::storage::testing
