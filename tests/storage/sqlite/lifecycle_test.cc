// SqliteRepository: opening files, refusing what cannot be opened, and closing cleanly (the rest of
// the lifecycle, on every backend: tests/storage/lifecycle_test.cc).
#include <fstream>

#include "storage/sqlite/migrations.h"
#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

class SqliteLifecycle : public ::testing::Test {
 protected:
  TempDir dir_;
};

TEST_F(SqliteLifecycle, OpensAFreshFileAtTheLatestSchema) {
  sqlite::SqliteRepository repo((dir_.path() / "fresh.db").string());
  EXPECT_EQ(repo.backend(), "sqlite");
  EXPECT_EQ(repo.schema_version(), sqlite::latest_sqlite_schema_version());
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "fresh.db"));
}

TEST_F(SqliteLifecycle, CreatesParentDirectories) {
  const std::filesystem::path path = dir_.path() / "var" / "lab" / "fftune.db";
  sqlite::SqliteRepository repo(path.string());
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST_F(SqliteLifecycle, DirectoryThatCannotBeCreatedIsUnavailable) {
  std::ofstream(dir_.path() / "plain-file") << "x";
  EXPECT_STORAGE_ERROR(sqlite::SqliteRepository((dir_.path() / "plain-file" / "sub" / "f.db").string()),
                       StorageError::Kind::kUnavailable, "cannot create the directory");
}

TEST_F(SqliteLifecycle, PathThatIsADirectoryIsUnavailable) {
  EXPECT_STORAGE_ERROR(sqlite::SqliteRepository(dir_.path().string()), StorageError::Kind::kUnavailable, "open");
}

TEST_F(SqliteLifecycle, FileThatIsNotADatabaseIsCorrupt) {
  const std::filesystem::path path = dir_.path() / "notes.db";
  std::ofstream(path) << std::string(4096, 'z');
  EXPECT_STORAGE_ERROR(sqlite::SqliteRepository(path.string()), StorageError::Kind::kCorrupt, "not a database");
}

TEST_F(SqliteLifecycle, InMemoryDatabaseIsRejected) {
  EXPECT_THROW(sqlite::SqliteRepository(":memory:"), std::invalid_argument);
}

TEST_F(SqliteLifecycle, ZeroConnectionsIsRejected) {
  sqlite::SqliteOptions options;
  options.max_connections = 0;
  EXPECT_THROW(sqlite::SqliteRepository((dir_.path() / "f.db").string(), options), std::invalid_argument);
}

TEST_F(SqliteLifecycle, CloseTruncatesTheWalEvenWhileAnotherConnectionIsOpen) {
  const std::filesystem::path path = dir_.path() / "wal.db";
  const std::filesystem::path wal = dir_.path() / "wal.db-wal";
  auto repo = std::make_unique<sqlite::SqliteRepository>(path.string());
  RawDb other(path);  // keeps the database open, so SQLite's own last-close checkpoint does not run
  EXPECT_EQ(other.text("SELECT count(*) FROM axes"), "0");
  repo->create_axis(make_axis("x"));
  ASSERT_GT(std::filesystem::file_size(wal), 0u);
  repo.reset();
  EXPECT_EQ(std::filesystem::file_size(wal), 0u);
  EXPECT_EQ(other.text("SELECT name FROM axes"), "x");
}

}  // namespace
}  // namespace fftune::storage::testing
