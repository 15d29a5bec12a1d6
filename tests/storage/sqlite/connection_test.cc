// The sqlite3 wrappers: error mapping, per-connection settings, transactions, statements.
#include "storage/sqlite/connection.h"

#include "storage/sqlite/database_file.h"
#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {
namespace {

using Kind = StorageError::Kind;
using sqlite::Connection;
using sqlite::error_kind;
using sqlite::Transaction;

TEST(SqliteErrorKind, MapsEachResultCodeFamily) {
  EXPECT_EQ(error_kind(SQLITE_BUSY), Kind::kUnavailable);
  EXPECT_EQ(error_kind(SQLITE_BUSY_SNAPSHOT), Kind::kUnavailable);
  EXPECT_EQ(error_kind(SQLITE_LOCKED), Kind::kUnavailable);
  EXPECT_EQ(error_kind(SQLITE_CANTOPEN), Kind::kUnavailable);
  EXPECT_EQ(error_kind(SQLITE_FULL), Kind::kFull);
  EXPECT_EQ(error_kind(SQLITE_CORRUPT), Kind::kCorrupt);
  EXPECT_EQ(error_kind(SQLITE_CORRUPT_INDEX), Kind::kCorrupt);
  EXPECT_EQ(error_kind(SQLITE_NOTADB), Kind::kCorrupt);
  EXPECT_EQ(error_kind(SQLITE_CONSTRAINT_FOREIGNKEY), Kind::kConflict);
  EXPECT_EQ(error_kind(SQLITE_CONSTRAINT_UNIQUE), Kind::kConflict);
  EXPECT_EQ(error_kind(SQLITE_ERROR), Kind::kInternal);
  EXPECT_EQ(error_kind(SQLITE_IOERR_WRITE), Kind::kInternal);
  EXPECT_EQ(error_kind(SQLITE_MISUSE), Kind::kInternal);
}

class SqliteConnection : public ::testing::Test {
 protected:
  std::filesystem::path db_path() const { return dir_.path() / "c.db"; }
  std::unique_ptr<Connection> connect() {
    return sqlite::open_database_file(db_path().string(), std::chrono::milliseconds(1234));
  }
  TempDir dir_;
};

TEST_F(SqliteConnection, FileIsInWalMode) {
  connect();
  RawDb raw(db_path());  // a separate handle sees the file's persistent journal mode
  EXPECT_EQ(raw.text("PRAGMA journal_mode"), "wal");
}

TEST_F(SqliteConnection, ForeignKeysAreOnForEveryConnection) {
  const std::unique_ptr<Connection> first = connect();
  Connection second(db_path().string(), std::chrono::milliseconds(10));
  EXPECT_EQ(first->query_text("PRAGMA foreign_keys"), "1");
  EXPECT_EQ(second.query_text("PRAGMA foreign_keys"), "1");
  RawDb raw(db_path());
  EXPECT_EQ(raw.text("PRAGMA foreign_keys"), "0");  // SQLite's default, which the wrapper overrides
}

TEST_F(SqliteConnection, SynchronousIsNormalAndBusyTimeoutIsSet) {
  const std::unique_ptr<Connection> connection = connect();
  EXPECT_EQ(connection->query_text("PRAGMA synchronous"), "1");  // NORMAL
  EXPECT_EQ(connection->query_text("PRAGMA busy_timeout"), "1234");
}

TEST_F(SqliteConnection, ErrorMessageCarriesSqliteErrmsg) {
  const std::unique_ptr<Connection> connection = connect();
  EXPECT_STORAGE_ERROR(connection->exec("SELECT * FROM missing_table"), Kind::kInternal, "no such table: missing_table");
}

TEST_F(SqliteConnection, ForeignKeyViolationIsAConflict) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE p (id INTEGER PRIMARY KEY); CREATE TABLE c (p_id INTEGER REFERENCES p(id))");
  EXPECT_STORAGE_ERROR(connection->exec("INSERT INTO c VALUES (5)"), Kind::kConflict, "FOREIGN KEY");
}

TEST_F(SqliteConnection, FullDatabaseIsFull) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE t (b BLOB)");
  connection->query_text("PRAGMA max_page_count = 8");  // a database of at most 8 pages
  EXPECT_STORAGE_ERROR(connection->exec("INSERT INTO t VALUES (zeroblob(1000000))"), Kind::kFull, "full");
}

TEST_F(SqliteConnection, TransactionRollsBackUnlessCommitted) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE t (x INTEGER)");
  try {
    Transaction transaction(*connection, Transaction::Mode::kWrite);
    connection->exec("INSERT INTO t VALUES (1)");
    throw std::runtime_error("boom");
  } catch (const std::runtime_error&) {
  }
  {
    Transaction transaction(*connection, Transaction::Mode::kWrite);
    connection->exec("INSERT INTO t VALUES (2)");
    transaction.commit();
  }
  EXPECT_EQ(connection->query_text("SELECT group_concat(x) FROM t"), "2");
  EXPECT_TRUE(connection->autocommit());
}

TEST_F(SqliteConnection, NestedUseOfTheSameSqlGetsItsOwnStatement) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2)");
  const std::string sql = "SELECT x FROM t WHERE x >= ? ORDER BY x";
  auto outer = connection->prepare(sql);
  outer->bind_int64(1, 1);
  ASSERT_TRUE(outer->step());
  {
    auto inner = connection->prepare(sql);
    inner->bind_int64(1, 2);
    ASSERT_TRUE(inner->step());
    EXPECT_EQ(inner->column_int64(0), 2);
  }
  EXPECT_EQ(outer->column_int64(0), 1);
  ASSERT_TRUE(outer->step());
  EXPECT_EQ(outer->column_int64(0), 2);
}

TEST_F(SqliteConnection, ReturnedStatementIsResetAndUnbound) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2)");
  const std::string sql = "SELECT count(*) FROM t WHERE x = ?";
  {
    auto first = connection->prepare(sql);
    first->bind_int64(1, 1);
    ASSERT_TRUE(first->step());
    EXPECT_EQ(first->column_int64(0), 1);
  }
  auto second = connection->prepare(sql);
  ASSERT_TRUE(second->step());  // unbound parameter is NULL: matches nothing
  EXPECT_EQ(second->column_int64(0), 0);
}

TEST_F(SqliteConnection, TextIsBoundVerbatim) {
  const std::unique_ptr<Connection> connection = connect();
  connection->exec("CREATE TABLE t (s TEXT)");
  using namespace std::string_literals;
  const std::string nasty = "'); DROP TABLE t; --\0tail"s;  // with an embedded NUL
  {
    auto insert = connection->prepare("INSERT INTO t VALUES (?)");
    insert->bind_text(1, nasty);
    insert->run();
  }
  auto select = connection->prepare("SELECT s FROM t");
  ASSERT_TRUE(select->step());
  EXPECT_EQ(select->column_text(0), nasty);
}

}  // namespace
}  // namespace fftune::storage::testing
