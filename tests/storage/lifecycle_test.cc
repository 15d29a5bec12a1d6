// Repository (every backend): opening a fresh database, reopening it, refusing a newer schema.
#include "storage/postgresql/pg_migrations.h"
#include "storage/sqlite/migrations.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

class Lifecycle : public RepositoryTest {
 protected:
  int latest() const {
    return sqlite() ? sqlite::latest_sqlite_schema_version() : postgresql::latest_postgresql_schema_version();
  }
};

TEST_P(Lifecycle, AFreshDatabaseIsAtTheLatestSchemaWithEveryVersionRecorded) {
  EXPECT_EQ(repo_->schema_version(), latest());
  EXPECT_EQ(repo_->backend(), backend());
  EXPECT_EQ(database().count("schema_migrations"), latest());
  EXPECT_EQ(database().text("SELECT min(version) FROM schema_migrations"), "1");
}

TEST_P(Lifecycle, BothBackendsKnowTheSameSchemaVersions) {
  EXPECT_EQ(sqlite::latest_sqlite_schema_version(), postgresql::latest_postgresql_schema_version());
  const auto sqlite_list = sqlite::sqlite_migrations();
  const auto postgres_list = postgresql::postgresql_migrations();
  ASSERT_EQ(sqlite_list.size(), postgres_list.size());
  for (std::size_t i = 0; i < sqlite_list.size(); ++i) {
    EXPECT_EQ(sqlite_list[i].version, postgres_list[i].version);
    EXPECT_STREQ(sqlite_list[i].description, postgres_list[i].description) << "version " << sqlite_list[i].version;
  }
}

TEST_P(Lifecycle, ReopeningAppliesNothingAndKeepsTheData) {
  const std::string applied = database().text("SELECT max(applied_at) FROM schema_migrations");
  const Id axis = repo_->create_axis(make_axis("kept")).id;
  reopen();
  EXPECT_EQ(repo_->schema_version(), latest());
  EXPECT_EQ(database().count("schema_migrations"), latest());
  EXPECT_EQ(database().text("SELECT max(applied_at) FROM schema_migrations"), applied);
  ASSERT_TRUE(repo_->get_axis(axis));
  EXPECT_EQ(repo_->get_axis(axis)->name, "kept");
}

TEST_P(Lifecycle, TwoRepositoriesOnOneDatabaseSeeEachOthersWrites) {
  const std::unique_ptr<Repository> other = open();
  const Id axis = repo_->create_axis(make_axis("shared")).id;
  ASSERT_TRUE(other->get_axis(axis));
  const Id job = other->create_job(make_job("bode", axis)).id;
  EXPECT_EQ(repo_->get_job(job)->axis_id, axis);
}

TEST_P(Lifecycle, ADatabaseAtANewerSchemaIsRefused) {
  database().exec("INSERT INTO schema_migrations (version, applied_at) VALUES (999, 'future')");
  repo_.reset();
  EXPECT_STORAGE_ERROR(open(), StorageError::Kind::kUnavailable, "schema version 999");
}

TEST_P(Lifecycle, OpenRepositoryTakesTheDatabasesUrl) {
  const std::unique_ptr<Repository> opened = open_repository(database_->url());
  EXPECT_EQ(opened->backend(), backend());
  EXPECT_EQ(opened->schema_version(), latest());
  const Id axis = repo_->create_axis(make_axis("by url")).id;
  EXPECT_TRUE(opened->get_axis(axis));
}

FFTUNE_ON_EVERY_BACKEND(Lifecycle);

}  // namespace
}  // namespace fftune::storage::testing
