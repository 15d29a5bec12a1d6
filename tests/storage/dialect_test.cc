// storage/sql/dialect.h: the placeholders of the statements both backends share.
#include <gtest/gtest.h>

#include <stdexcept>

#include "storage/sql/controller_rows.h"
#include "storage/sql/dialect.h"

namespace fftune::storage::sql {
namespace {

TEST(Dialect, PlaceholdersAreNumberedInOrderForPostgres) {
  EXPECT_EQ(placeholders("SELECT a FROM t WHERE x = ? AND y < ? LIMIT ?", Dialect::kPostgres), "SELECT a FROM t WHERE x = $1 AND y < $2 LIMIT $3");
  EXPECT_EQ(placeholders("SELECT a FROM t WHERE x = ? AND y < ? LIMIT ?", Dialect::kSqlite), "SELECT a FROM t WHERE x = ? AND y < ? LIMIT ?");
  EXPECT_EQ(placeholders("SELECT 1", Dialect::kPostgres), "SELECT 1");
  // Ten or more: $10 is one placeholder, not $1 followed by 0.
  EXPECT_EQ(placeholders(kInsertController, Dialect::kPostgres).find("$9, $10)") != std::string::npos, true);
}

TEST(Dialect, AQuestionMarkInALiteralIsRefused) {
  EXPECT_THROW(placeholders("SELECT '?' FROM t WHERE x = ?", Dialect::kPostgres), std::logic_error);
  // Outside the quotes it is a placeholder again.
  EXPECT_EQ(placeholders("SELECT 'a' FROM t WHERE x = ?", Dialect::kPostgres), "SELECT 'a' FROM t WHERE x = $1");
}

TEST(Dialect, InsertsAnswerTheirIdAsEachBackendReadsIt) {
  EXPECT_EQ(insert_returning_id("INSERT INTO t (a) VALUES (?)", Dialect::kPostgres), "INSERT INTO t (a) VALUES ($1) RETURNING id");
  EXPECT_EQ(insert_returning_id("INSERT INTO t (a) VALUES (?)", Dialect::kSqlite), "INSERT INTO t (a) VALUES (?)");
}

}  // namespace
}  // namespace fftune::storage::sql
