// SqliteRepository against a write lock held by another process (the concurrency that every
// backend shares: tests/storage/concurrency_test.cc).
#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

class SqliteConcurrency : public SqliteFixture {};

TEST_F(SqliteConcurrency, WriteLockHeldElsewhereIsUnavailableAfterTheTimeoutAndWritesNothing) {
  sqlite::SqliteOptions options;
  options.busy_timeout = std::chrono::milliseconds(100);
  repo_ = open(options);
  RawDb other(db_path());
  other.exec("BEGIN IMMEDIATE");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_STORAGE_ERROR(repo_->create_axis(make_axis("blocked")), StorageError::Kind::kUnavailable, "locked");
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(90));
  EXPECT_EQ(repo_->list_axes({}).total, 0);  // reads go on during the other's write (WAL)
  other.exec("COMMIT");
  EXPECT_GT(repo_->create_axis(make_axis("after")).id, 0);
  EXPECT_EQ(repo_->list_axes({}).total, 1);
}

}  // namespace
}  // namespace fftune::storage::testing
