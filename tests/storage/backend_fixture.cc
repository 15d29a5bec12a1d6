#include "tests/storage/backend_fixture.h"

#include <pqxx/pqxx>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>

#include "storage/postgresql/pg_repository.h"
#include "storage/postgresql/pg_url.h"

namespace fftune::storage::testing {

std::optional<std::string> test_postgres_url() {
  const char* url = std::getenv(kPostgresUrlVariable);
  if (url == nullptr || *url == '\0') return std::nullopt;
  return std::string(url);
}

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// --- SQLite ----------------------------------------------------------------------------------------

class SqliteRaw final : public RawAccess {
 public:
  explicit SqliteRaw(std::filesystem::path path) : path_(std::move(path)) {}
  void exec(const std::string& sql) override { RawDb(path_).exec(sql); }
  std::string text(const std::string& sql) override { return RawDb(path_).text(sql); }
  std::string error_of(const std::string& sql) override {
    RawDb raw(path_);
    raw.exec("PRAGMA foreign_keys=ON");
    try {
      raw.exec(sql);
    } catch (const std::runtime_error& error) {
      return lower(error.what());
    }
    return "";
  }
  void refuse(const std::string& table, const std::string& event, const std::string& condition) override {
    exec("CREATE TRIGGER refuse_" + std::to_string(++triggers_) + " BEFORE " + event + " ON " + table + " WHEN " +
         condition + " BEGIN SELECT RAISE(ABORT, 'refused by test'); END");
  }
  std::string last_id(const std::string& table) override {
    return text("SELECT seq FROM sqlite_sequence WHERE name = '" + table + "'");
  }

 private:
  std::filesystem::path path_;
  int triggers_ = 0;
};

class SqliteDatabase final : public TestDatabase {
 public:
  SqliteDatabase() : raw_(path()) {}
  std::unique_ptr<Repository> open(Clock clock) override {
    sqlite::SqliteOptions options;
    options.clock = std::move(clock);
    return std::make_unique<sqlite::SqliteRepository>(path().string(), std::move(options));
  }
  RawAccess& raw() override { return raw_; }
  std::string url() const override { return "sqlite:" + path().string(); }
  int terminate_sessions() override { throw std::logic_error("an SQLite database has no server sessions"); }

 private:
  std::filesystem::path path() const { return dir_.path() / "fftune.db"; }
  TempDir dir_;
  SqliteRaw raw_;
};

// --- PostgreSQL --------------------------------------------------------------------------------------

/// The server URL with search_path set to schema, and the schema's name as application_name (so
/// that a test can find its own sessions in pg_stat_activity).
std::string schema_url(const std::string& server, const std::string& schema) {
  return postgresql::with_default_parameter(
      postgresql::with_default_parameter(server, "options", "-csearch_path%3D" + schema), "application_name", schema);
}

class PostgresRaw final : public RawAccess {
 public:
  explicit PostgresRaw(const std::string& url) : connection_(url) {
    pqxx::nontransaction session(connection_);
    session.exec("SET client_min_messages = warning");
  }
  void exec(const std::string& sql) override {
    try {
      pqxx::work transaction(connection_);
      transaction.exec(sql);
      transaction.commit();
    } catch (const std::exception& error) {
      throw std::runtime_error("raw exec failed: " + std::string(error.what()) + " in " + sql);
    }
  }
  std::string text(const std::string& sql) override {
    pqxx::work transaction(connection_);
    const pqxx::result rows = transaction.exec(sql);
    transaction.commit();
    if (rows.empty() || rows[0][0].is_null()) return "";
    return rows[0][0].c_str();
  }
  std::string error_of(const std::string& sql) override {
    try {
      exec(sql);
    } catch (const std::runtime_error& error) {
      return lower(error.what());
    }
    return "";
  }
  void refuse(const std::string& table, const std::string& event, const std::string& condition) override {
    const std::string name = "refuse_" + std::to_string(++triggers_);
    exec("CREATE FUNCTION " + name +
         "() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN RAISE EXCEPTION 'refused by test' USING ERRCODE = "
         "'integrity_constraint_violation'; END $$");
    exec("CREATE TRIGGER " + name + " BEFORE " + event + " ON " + table + " FOR EACH ROW WHEN (" + condition +
         ") EXECUTE FUNCTION " + name + "()");
  }
  int backend_pid() const { return connection_.backendpid(); }
  std::string last_id(const std::string& table) override {
    const std::string sequence = text("SELECT pg_get_serial_sequence('" + table + "', 'id')");
    return text("SELECT CASE WHEN is_called THEN last_value::text END FROM " + sequence);
  }

 private:
  pqxx::connection connection_;
  int triggers_ = 0;
};

class PostgresDatabase final : public TestDatabase {
 public:
  explicit PostgresDatabase(const std::string& server)
      : server_(server), schema_(next_schema_name()), admin_(server) {
    pqxx::work transaction(admin_);
    transaction.exec("CREATE SCHEMA " + schema_);
    transaction.commit();
    raw_ = std::make_unique<PostgresRaw>(url());
  }
  ~PostgresDatabase() override {
    raw_.reset();
    try {
      pqxx::work transaction(admin_);
      transaction.exec("SET client_min_messages = warning");
      transaction.exec("DROP SCHEMA " + schema_ + " CASCADE");
      transaction.commit();
    } catch (const std::exception& error) {
      ADD_FAILURE() << "could not drop test schema " << schema_ << ": " << error.what();
    }
  }
  std::unique_ptr<Repository> open(Clock clock) override {
    postgresql::PostgresOptions options;
    options.clock = std::move(clock);
    return std::make_unique<postgresql::PostgresRepository>(url(), std::move(options));
  }
  RawAccess& raw() override { return *raw_; }
  std::string url() const override { return schema_url(server_, schema_); }
  int terminate_sessions() override {
    pqxx::work transaction(admin_);
    const pqxx::result ended = transaction.exec_params(
        "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = $1 AND pid <> $2", schema_,
        raw_->backend_pid());
    transaction.commit();
    // pg_terminate_backend only signals: wait until the sessions are gone.
    for (int i = 0; i < 500; ++i) {
      pqxx::work check(admin_);
      const std::string left = check.exec_params(
          "SELECT count(*) FROM pg_stat_activity WHERE application_name = $1 AND pid <> $2", schema_,
          raw_->backend_pid())[0][0].c_str();
      check.commit();
      if (left == "0") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return static_cast<int>(ended.size());
  }

 private:
  static std::string next_schema_name() {
    static std::atomic<int> counter{0};
    return "fftune_test_" + std::to_string(getpid()) + "_" + std::to_string(++counter);
  }
  std::string server_;
  std::string schema_;
  pqxx::connection admin_;
  std::unique_ptr<PostgresRaw> raw_;
};

}  // namespace

std::unique_ptr<TestDatabase> make_test_database(const std::string& backend) {
  if (backend == "sqlite") return std::make_unique<SqliteDatabase>();
  if (backend == "postgresql") {
    const std::optional<std::string> server = test_postgres_url();
    if (!server) throw std::runtime_error(std::string(kPostgresUrlVariable) + " is not set");
    return std::make_unique<PostgresDatabase>(*server);
  }
  throw std::invalid_argument("unknown test backend \"" + backend + "\"");
}

}  // namespace fftune::storage::testing
