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

TEST_F(SqliteMigrations, VersionsAreOneTwoThreeInOrder) {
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
