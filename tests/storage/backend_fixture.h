#pragma once
// The fixture of the backend-neutral storage tests: each test runs once per backend ("sqlite",
// "postgresql") on a fresh, empty database of its own, with a fixed clock, and can look at the
// database behind the repository through raw SQL. The PostgreSQL instances need a server: the
// environment variable FFTUNE_TEST_POSTGRES holds its URL (./fftune.sh test and ./fftune.sh
// pg-start provide one); without it they are skipped. Each PostgreSQL test gets a schema of its
// own in that database (search_path through the URL's options), dropped afterwards.

#include <memory>
#include <optional>
#include <string>

#include "tests/storage/storage_test_support.h"

namespace fftune::storage::testing {

/// The environment variable that names the PostgreSQL server of the tests.
inline constexpr const char* kPostgresUrlVariable = "FFTUNE_TEST_POSTGRES";

/// FFTUNE_TEST_POSTGRES, or nullopt if unset or empty.
std::optional<std::string> test_postgres_url();

/// Raw SQL on the database behind a repository, outside it. The SQL the tests write here is the
/// part both dialects share (count(*), plain SELECT / INSERT / UPDATE).
class RawAccess {
 public:
  virtual ~RawAccess() = default;
  /// Runs SQL (one or more statements). @throws std::runtime_error with the database's message.
  virtual void exec(const std::string& sql) = 0;
  /// The first column of the first row as text ("" if no row or NULL).
  virtual std::string text(const std::string& sql) = 0;
  std::int64_t count(const std::string& table) { return std::stoll(text("SELECT count(*) FROM " + table)); }
  /// Runs SQL with the foreign keys enforced, as a stray client would. @return the error message
  /// in lower case, or "" if it succeeded.
  virtual std::string error_of(const std::string& sql) = 0;
  /// From now on, every insert ("INSERT") or update ("UPDATE") of a table row for which condition
  /// (SQL over NEW, e.g. "NEW.name = 'phase'") holds fails with a constraint violation whose
  /// message is "refused by test".
  virtual void refuse(const std::string& table, const std::string& event, const std::string& condition) = 0;
  /// The last id the table's id sequence handed out ("" if none yet).
  virtual std::string last_id(const std::string& table) = 0;
};

/// A fresh, empty database for one test; removed with the object.
class TestDatabase {
 public:
  virtual ~TestDatabase() = default;
  /// Opens a repository on it (the first call creates the schema; each call is a new repository,
  /// as another daemon would open it).
  virtual std::unique_ptr<Repository> open(Clock clock) = 0;
  virtual RawAccess& raw() = 0;
  /// The storage URL of the database, as open_repository takes it.
  virtual std::string url() const = 0;
  /// PostgreSQL: ends every server session of this test's repositories (pg_terminate_backend, as
  /// an administrator or a server restart would), not the raw access's. @return how many.
  /// @throws std::logic_error for SQLite, which has no sessions.
  virtual int terminate_sessions() = 0;
};

/// "sqlite" → a file in a fresh temporary directory; "postgresql" → a fresh schema on the server of
/// FFTUNE_TEST_POSTGRES (which must be set).
std::unique_ptr<TestDatabase> make_test_database(const std::string& backend);

/// The parameterized fixture: GetParam() is the backend.
class RepositoryTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "postgresql" && !test_postgres_url()) {
      GTEST_SKIP() << kPostgresUrlVariable << " is not set: PostgreSQL instances need a server URL there "
                   << "(./fftune.sh pg-start prints one)";
    }
    database_ = make_test_database(GetParam());
    repo_ = open();
  }
  void TearDown() override {
    repo_.reset();
    database_.reset();
  }

  const std::string& backend() const { return GetParam(); }
  bool sqlite() const { return GetParam() == "sqlite"; }
  /// A new repository on the test's database (another daemon), with the fixed clock unless given one.
  std::unique_ptr<Repository> open(Clock clock = {}) {
    return database_->open(clock ? std::move(clock) : clock_.clock());
  }
  /// Closes the repository and opens the database again.
  void reopen() {
    repo_.reset();
    repo_ = open();
  }
  RawAccess& database() { return database_->raw(); }

  FixedClock clock_;
  std::unique_ptr<TestDatabase> database_;
  std::unique_ptr<Repository> repo_;
};

/// The fixture of the PostgreSQL-only tests: a fresh schema per test, skipped without
/// FFTUNE_TEST_POSTGRES.
class PostgresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test_postgres_url()) {
      GTEST_SKIP() << kPostgresUrlVariable << " is not set: PostgreSQL tests need a server URL there "
                   << "(./fftune.sh pg-start prints one)";
    }
    database_ = make_test_database("postgresql");
  }
  void TearDown() override { database_.reset(); }
  RawAccess& database() { return database_->raw(); }

  FixedClock clock_;
  std::unique_ptr<TestDatabase> database_;
};

/// Name of a backend instance ("sqlite", "postgresql").
inline std::string backend_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

/// Runs every TEST_P of Suite against both backends.
#define FFTUNE_ON_EVERY_BACKEND(Suite) \
  INSTANTIATE_TEST_SUITE_P(, Suite, ::testing::Values(std::string("sqlite"), std::string("postgresql")), \
                           ::fftune::storage::testing::backend_name)

}  // namespace fftune::storage::testing
