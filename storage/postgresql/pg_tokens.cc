// PostgresRepository: API tokens (records only: the server hashes, storage never sees a secret).
#include "storage/postgresql/pg_repository_internal.h"
#include "storage/sql/record_rows.h"

namespace fftune::storage::postgresql {

namespace {

using sql::kTokenColumns;

TokenRecord read_token(const pqxx::row& row) { return sql::read_token(PgRow{row}); }

}  // namespace

TokenRecord PostgresRepository::create_token(const NewToken& token) {
  require_valid_token(token);
  TokenRecord record;
  record.key_id = token.key_id;
  record.user = token.user;
  record.role = token.role;
  record.salt_hex = token.salt_hex;
  record.hash_hex = token.hash_hex;
  record.created_by = token.created_by;
  record.expires_at = token.expires_at;
  record.id = write("create token", [this, &record](Transaction& transaction) {
    // Checked first so that a refused token takes no id; ON CONFLICT covers two daemons creating
    // one key_id at the same moment (the second then gets no row back).
    if (!transaction.exec_params("SELECT 1 FROM tokens WHERE key_id = $1", record.key_id).empty()) {
      throw StorageError(StorageError::Kind::kConflict, token_exists_message(record.key_id));
    }
    record.created_at = clock_();
    const pqxx::result inserted = transaction.exec_params(
        "INSERT INTO tokens (key_id, user_name, role, salt_hex, hash_hex, created_at, created_by, expires_at) "
        "VALUES ($1, $2, $3, $4, $5, $6, $7, $8) ON CONFLICT (key_id) DO NOTHING RETURNING id",
        record.key_id, record.user, record.role, record.salt_hex, record.hash_hex, record.created_at,
        record.created_by, nullable_text(record.expires_at));
    if (inserted.empty()) throw StorageError(StorageError::Kind::kConflict, token_exists_message(record.key_id));
    return returned_id(inserted);
  });
  return record;
}

std::optional<TokenRecord> PostgresRepository::get_token(const std::string& key_id) {
  return read("get token", [&key_id](Transaction& transaction) -> std::optional<TokenRecord> {
    const pqxx::result rows =
        transaction.exec_params(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE key_id = $1", key_id);
    if (rows.empty()) return std::nullopt;
    return read_token(rows[0]);
  });
}

std::vector<TokenRecord> PostgresRepository::list_tokens() {
  return read("list tokens", [](Transaction& transaction) {
    std::vector<TokenRecord> tokens;
    for (const pqxx::row& row : transaction.exec(std::string("SELECT ") + kTokenColumns + " FROM tokens ORDER BY id")) {
      tokens.push_back(read_token(row));
    }
    return tokens;
  });
}

bool PostgresRepository::revoke_token(const std::string& key_id) {
  return write("revoke token", [this, &key_id](Transaction& transaction) {
    const pqxx::result revoked = transaction.exec_params(
        "UPDATE tokens SET revoked_at = coalesce(revoked_at, $1) WHERE key_id = $2", clock_(), key_id);
    return revoked.affected_rows() > 0;
  });
}

}  // namespace fftune::storage::postgresql
