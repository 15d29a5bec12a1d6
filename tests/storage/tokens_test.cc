// Repository (every backend): API token records (create, look up, list, revoke).
#include "core/common/error.h"
#include "tests/storage/backend_fixture.h"

namespace fftune::storage::testing {
namespace {

NewToken make_token(const std::string& key_id, const std::string& role = "write") {
  NewToken token;
  token.key_id = key_id;
  token.user = "alice";
  token.role = role;
  token.salt_hex = "00ff10ee";
  token.hash_hex = "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08";
  token.created_by = "admin";
  return token;
}

class Tokens : public RepositoryTest {};

TEST_P(Tokens, CreateStoresEveryFieldAndStampsCreatedAt) {
  NewToken token = make_token("k1", "admin");
  token.expires_at = "2027-01-01T00:00:00.000Z";
  const TokenRecord created = repo_->create_token(token);
  EXPECT_GT(created.id, 0);
  EXPECT_TRUE(created.created_at.starts_with("2026-12-14T20:51:")) << created.created_at;  // the injected clock
  const std::optional<TokenRecord> stored = repo_->get_token("k1");
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->id, created.id);
  EXPECT_EQ(stored->key_id, "k1");
  EXPECT_EQ(stored->user, "alice");
  EXPECT_EQ(stored->role, "admin");
  EXPECT_EQ(stored->salt_hex, token.salt_hex);
  EXPECT_EQ(stored->hash_hex, token.hash_hex);
  EXPECT_EQ(stored->created_at, created.created_at);
  EXPECT_EQ(stored->created_by, "admin");
  EXPECT_EQ(stored->expires_at, "2027-01-01T00:00:00.000Z");
  EXPECT_EQ(stored->revoked_at, "");
}

TEST_P(Tokens, NeverExpiringTokenHasAnEmptyExpiry) {
  repo_->create_token(make_token("k1"));
  EXPECT_EQ(repo_->get_token("k1")->expires_at, "");
  RawAccess& raw = database();
  EXPECT_EQ(raw.text("SELECT count(*) FROM tokens WHERE expires_at IS NULL AND revoked_at IS NULL"), "1");
}

TEST_P(Tokens, RoleIsStoredAsGiven) {
  repo_->create_token(make_token("k1", "Read-Only?"));
  EXPECT_EQ(repo_->get_token("k1")->role, "Read-Only?");
}

TEST_P(Tokens, ADuplicateKeyIdIsAConflictNamingItAndWritesNothing) {
  repo_->create_token(make_token("k1"));
  NewToken again = make_token("k1", "admin");
  again.user = "mallory";
  EXPECT_STORAGE_ERROR(repo_->create_token(again), StorageError::Kind::kConflict, "token key_id \"k1\" already exists");
  EXPECT_EQ(repo_->get_token("k1")->user, "alice");
  EXPECT_EQ(repo_->list_tokens().size(), 1u);
}

TEST_P(Tokens, KeyIdsAreCaseSensitive) {
  repo_->create_token(make_token("abc"));
  EXPECT_NO_THROW(repo_->create_token(make_token("ABC")));
  EXPECT_FALSE(repo_->get_token("Abc"));
}

TEST_P(Tokens, EmptyRequiredFieldsAreInvalidArguments) {
  const auto field_of = [this](NewToken token) {
    try {
      repo_->create_token(token);
    } catch (const InvalidArgument& error) {
      return error.field();
    }
    return std::string("no error");
  };
  NewToken token = make_token("");
  EXPECT_EQ(field_of(token), "key_id");
  token = make_token("k");
  token.user = "";
  EXPECT_EQ(field_of(token), "user");
  token = make_token("k");
  token.salt_hex = "";
  EXPECT_EQ(field_of(token), "salt_hex");
  token = make_token("k");
  token.hash_hex = "";
  EXPECT_EQ(field_of(token), "hash_hex");
  EXPECT_TRUE(repo_->list_tokens().empty());
}

TEST_P(Tokens, GetOfAnUnknownKeyIsNullopt) {
  EXPECT_FALSE(repo_->get_token("nope"));
  repo_->create_token(make_token("k1"));
  EXPECT_FALSE(repo_->get_token("k2"));
  EXPECT_FALSE(repo_->get_token(""));
}

TEST_P(Tokens, ListIsOldestFirstWithRevokedOnesIncluded) {
  repo_->create_token(make_token("first"));
  repo_->create_token(make_token("second"));
  repo_->create_token(make_token("third"));
  ASSERT_TRUE(repo_->revoke_token("second"));
  const std::vector<TokenRecord> tokens = repo_->list_tokens();
  ASSERT_EQ(tokens.size(), 3u);
  EXPECT_EQ(tokens[0].key_id, "first");
  EXPECT_EQ(tokens[1].key_id, "second");
  EXPECT_NE(tokens[1].revoked_at, "");
  EXPECT_EQ(tokens[2].key_id, "third");
  EXPECT_EQ(tokens[2].revoked_at, "");
}

TEST_P(Tokens, RevokeSetsTheTimeOnceAndIsIdempotent) {
  repo_->create_token(make_token("k1"));
  ASSERT_TRUE(repo_->revoke_token("k1"));
  const std::string first = repo_->get_token("k1")->revoked_at;
  EXPECT_FALSE(first.empty());
  EXPECT_GT(first, repo_->get_token("k1")->created_at);
  EXPECT_TRUE(repo_->revoke_token("k1"));
  EXPECT_EQ(repo_->get_token("k1")->revoked_at, first);
}

TEST_P(Tokens, RevokeOfAnUnknownKeyIsFalse) {
  EXPECT_FALSE(repo_->revoke_token("ghost"));
  repo_->create_token(make_token("k1"));
  EXPECT_FALSE(repo_->revoke_token("k2"));
  EXPECT_EQ(repo_->get_token("k1")->revoked_at, "");
}

TEST_P(Tokens, TokensSurviveAReopen) {
  repo_->create_token(make_token("k1"));
  repo_->revoke_token("k1");
  const TokenRecord before = *repo_->get_token("k1");
  reopen();
  const std::optional<TokenRecord> after = repo_->get_token("k1");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->id, before.id);
  EXPECT_EQ(after->hash_hex, before.hash_hex);
  EXPECT_EQ(after->revoked_at, before.revoked_at);
  EXPECT_EQ(after->created_at, before.created_at);
}

TEST_P(Tokens, KeyIdsWithQuotesAreValuesNotSql) {
  const std::string key = "k'); DROP TABLE tokens; --";
  repo_->create_token(make_token(key));
  EXPECT_EQ(repo_->get_token(key)->key_id, key);
  EXPECT_TRUE(repo_->revoke_token(key));
  EXPECT_EQ(repo_->list_tokens().size(), 1u);
}

FFTUNE_ON_EVERY_BACKEND(Tokens);

}  // namespace
}  // namespace fftune::storage::testing
