#include "tests/server/test_postgres.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace fftune::testing {

std::string test_postgres_server() {
  const char* server = std::getenv("FFTUNE_TEST_POSTGRES");
  return server == nullptr ? std::string() : std::string(server);
}

std::string psql(const std::string& url, const std::string& sql) {
  std::string out;
  FILE* pipe = popen(("psql '" + url + "' -v ON_ERROR_STOP=1 -tAc \"" + sql + "\" 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run psql";
    return out;
  }
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  EXPECT_EQ(pclose(pipe), 0) << sql << ": " << out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

PostgresSchema::PostgresSchema(const std::string& prefix) : server_(test_postgres_server()) {
  static int counter = 0;
  name_ = prefix + "_" + std::to_string(getpid()) + "_" + std::to_string(++counter);
  psql(server_, "DROP SCHEMA IF EXISTS " + name_ + " CASCADE; CREATE SCHEMA " + name_);
}

PostgresSchema::~PostgresSchema() { psql(server_, "DROP SCHEMA " + name_ + " CASCADE"); }

std::string PostgresSchema::storage_url() const {
  return server_ + (server_.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" + name_;
}

std::string PostgresSchema::query(const std::string& sql) const { return psql(storage_url(), sql); }

}  // namespace fftune::testing
