// SqliteRepository: API tokens (records only: the server hashes, storage never sees a secret).
#include "storage/common/record_checks.h"
#include "storage/sqlite/sqlite_repository_internal.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::sqlite {

namespace {

using sql::kTokenColumns;

TokenRecord read_token(const Statement& row) { return sql::read_token(StatementRow{row}); }

std::optional<TokenRecord> find_token(Connection& connection, const std::string& key_id) {
  auto select = connection.prepare(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE key_id = ?");
  select->bind_text(1, key_id);
  if (!select->step()) return std::nullopt;
  return read_token(*select);
}

}  // namespace

TokenRecord SqliteRepository::create_token(const NewToken& token) {
  require_valid_token(token);
  TokenRecord record;
  record.key_id = token.key_id;
  record.user = token.user;
  record.role = token.role;
  record.salt_hex = token.salt_hex;
  record.hash_hex = token.hash_hex;
  record.created_by = token.created_by;
  record.expires_at = token.expires_at;
  record.id = write([this, &record](Connection& connection) {
    if (find_token(connection, record.key_id)) {
      throw StorageError(StorageError::Kind::kConflict, token_exists_message(record.key_id));
    }
    record.created_at = clock_();
    auto insert = connection.prepare(
        "INSERT INTO tokens (key_id, user_name, role, salt_hex, hash_hex, created_at, created_by, expires_at) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    insert->bind_text(1, record.key_id);
    insert->bind_text(2, record.user);
    insert->bind_text(3, record.role);
    insert->bind_text(4, record.salt_hex);
    insert->bind_text(5, record.hash_hex);
    insert->bind_text(6, record.created_at);
    insert->bind_text(7, record.created_by);
    if (record.expires_at.empty()) {
      insert->bind_null(8);
    } else {
      insert->bind_text(8, record.expires_at);
    }
    insert->run();
    return connection.last_insert_rowid();
  });
  return record;
}

std::optional<TokenRecord> SqliteRepository::get_token(const std::string& key_id) {
  return read([&key_id](Connection& connection) { return find_token(connection, key_id); });
}

std::vector<TokenRecord> SqliteRepository::list_tokens() {
  return read([](Connection& connection) {
    auto select = connection.prepare(std::string("SELECT ") + kTokenColumns + " FROM tokens ORDER BY id");
    std::vector<TokenRecord> tokens;
    while (select->step()) tokens.push_back(read_token(*select));
    return tokens;
  });
}

bool SqliteRepository::revoke_token(const std::string& key_id) {
  return write([this, &key_id](Connection& connection) {
    auto revoke = connection.prepare("UPDATE tokens SET revoked_at = coalesce(revoked_at, ?) WHERE key_id = ?");
    revoke->bind_text(1, clock_());
    revoke->bind_text(2, key_id);
    revoke->run();
    return connection.changes() > 0;
  });
}

}  // namespace fftune::storage::sqlite
