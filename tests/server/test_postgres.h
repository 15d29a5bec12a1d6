#pragma once
// A fresh schema on the test PostgreSQL server for API tests that run fftuned on PostgreSQL.
// ./fftune.sh test starts a throwaway server and exports FFTUNE_TEST_POSTGRES (its URL);
// ./fftune.sh pg-start prints the export line for running the tests by hand.
#include <string>

namespace fftune::testing {

/// FFTUNE_TEST_POSTGRES, or empty when it is not set (the PostgreSQL instances then skip).
std::string test_postgres_server();

/// The first line psql prints for one SQL command against url (the test fails if psql does).
std::string psql(const std::string& url, const std::string& sql);

/// A schema of its own ("<prefix>_<pid>_<n>") on the test server, created empty by the
/// constructor and dropped with everything in it by the destructor. The server must be set
/// (check test_postgres_server() first and skip without it).
class PostgresSchema {
 public:
  explicit PostgresSchema(const std::string& prefix);
  ~PostgresSchema();
  PostgresSchema(const PostgresSchema&) = delete;
  PostgresSchema& operator=(const PostgresSchema&) = delete;

  const std::string& name() const { return name_; }
  /// The storage URL of the schema (search_path set through libpq's options parameter).
  std::string storage_url() const;
  /// " --storage '<storage_url()>'", to append to a Daemon's arguments.
  std::string storage_args() const { return " --storage '" + storage_url() + "'"; }
  /// psql() on the server with this schema first on the search path.
  std::string query(const std::string& sql) const;

 private:
  std::string server_;
  std::string name_;
};

}  // namespace fftune::testing
