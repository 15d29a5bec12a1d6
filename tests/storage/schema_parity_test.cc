// Both backends reach the same schema: after their migrations, SQLite and PostgreSQL have the
// same tables, each with the same columns, each column NOT NULL in both or in neither, and the
// same foreign keys (column → table). Types are each dialect's own and are not compared. A
// migration added to one backend and forgotten in the other fails here, naming what differs.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <string>

#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

std::set<std::string> split(const std::string& text) {
  std::set<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.insert(item);
  return out;
}

std::string difference(const std::set<std::string>& a, const std::set<std::string>& b) {
  std::string out;
  for (const auto& x : a)
    if (!b.count(x)) out += "  " + x + "\n";
  return out.empty() ? "  (none)\n" : out;
}

struct Schema {
  std::set<std::string> columns;       ///< table.column:null|notnull
  std::set<std::string> foreign_keys;  ///< table.column->table
};

Schema sqlite_schema(RawAccess& db) {
  // The id of every table is its INTEGER PRIMARY KEY (the rowid): not null, though table_info
  // says notnull = 0 for it.
  return {split(db.text("SELECT group_concat(m.name || '.' || p.name || ':' || "
                        "CASE WHEN p.\"notnull\" = 1 OR p.pk > 0 THEN 'notnull' ELSE 'null' END, ',') "
                        "FROM sqlite_master m JOIN pragma_table_info(m.name) p "
                        "WHERE m.type = 'table' AND m.name NOT LIKE 'sqlite_%'")),
          split(db.text("SELECT group_concat(m.name || '.' || f.\"from\" || '->' || f.\"table\", ',') "
                        "FROM sqlite_master m JOIN pragma_foreign_key_list(m.name) f WHERE m.type = 'table'"))};
}

Schema postgres_schema(RawAccess& db) {
  return {split(db.text("SELECT string_agg(table_name || '.' || column_name || ':' || "
                        "CASE WHEN is_nullable = 'NO' THEN 'notnull' ELSE 'null' END, ',') "
                        "FROM information_schema.columns WHERE table_schema = current_schema()")),
          split(db.text("SELECT string_agg(kcu.table_name || '.' || kcu.column_name || '->' || ccu.table_name, ',') "
                        "FROM information_schema.table_constraints tc "
                        "JOIN information_schema.key_column_usage kcu ON kcu.constraint_name = tc.constraint_name "
                        "AND kcu.constraint_schema = tc.constraint_schema "
                        "JOIN information_schema.constraint_column_usage ccu ON ccu.constraint_name = tc.constraint_name "
                        "AND ccu.constraint_schema = tc.constraint_schema "
                        "WHERE tc.constraint_type = 'FOREIGN KEY' AND tc.table_schema = current_schema()"))};
}

TEST(SchemaParity, BothBackendsReachTheSameTablesColumnsAndForeignKeys) {
  if (!test_postgres_url()) GTEST_SKIP() << kPostgresUrlVariable << " is not set: the PostgreSQL half needs a server";
  auto sqlite = make_test_database("sqlite");
  auto postgres = make_test_database("postgresql");
  FixedClock clock;
  const auto a = sqlite->open(clock.clock());
  const auto b = postgres->open(clock.clock());
  const Schema s = sqlite_schema(sqlite->raw());
  const Schema p = postgres_schema(postgres->raw());
  ASSERT_GT(s.columns.size(), 50u) << "the SQLite schema read back empty";
  ASSERT_GT(p.columns.size(), 50u) << "the PostgreSQL schema read back empty";
  EXPECT_EQ(s.columns, p.columns) << "columns only in SQLite:\n" << difference(s.columns, p.columns) << "columns only in PostgreSQL:\n"
                                  << difference(p.columns, s.columns);
  EXPECT_EQ(s.foreign_keys, p.foreign_keys) << "foreign keys only in SQLite:\n" << difference(s.foreign_keys, p.foreign_keys)
                                            << "foreign keys only in PostgreSQL:\n" << difference(p.foreign_keys, s.foreign_keys);
  EXPECT_EQ(a->schema_version(), b->schema_version());
  // The comparison sees a drift: a column one backend's migration would add alone.
  sqlite->raw().exec("ALTER TABLE axes ADD COLUMN colour TEXT");
  const Schema drifted = sqlite_schema(sqlite->raw());
  EXPECT_NE(drifted.columns, p.columns);
  EXPECT_EQ(difference(drifted.columns, p.columns), "  axes.colour:null\n");
  std::printf("[ schema ] %zu columns and %zu foreign keys alike in both backends\n", s.columns.size(), s.foreign_keys.size());
}

}  // namespace
}  // namespace fftune::storage::testing
