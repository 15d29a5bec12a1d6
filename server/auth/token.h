#pragma once
/// @file
/// Bearer tokens: issuing, verifying, revoking (DESIGN.md "The command line", issue 6 "Users,
/// tokens, roles").
///
/// A token reads `fftune_<key id>_<secret>`: the key id is 12 lower-case hex characters (6 random
/// bytes; public, it names the token in `token list` and `token revoke`), the secret 64 hex
/// characters (32 random bytes from OpenSSL's RAND_bytes). The database keeps only the key id, a
/// 16-byte random salt and SHA-256(salt ‖ secret); the secret is printed once, at creation. The
/// secret carries 256 bits of entropy, so a single salted SHA-256 is as strong as a slow password
/// hash would be here, and it costs microseconds per request. Hashes are compared in constant time
/// (CRYPTO_memcmp).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/role.h"
#include "storage/repository.h"

namespace fftune::server {

/// Who is calling: the token's user and role (or the loopback default "local"/admin when auth is off).
struct Principal {
  std::string user;
  Role role = Role::kRead;
};

/// A newly issued token: the full token text (shown once) and what was stored.
struct IssuedToken {
  std::string token;
  storage::TokenRecord record;
};

/// True for 1 … 64 characters of letters, digits and . _ @ - (token users and proxy-named users).
bool is_valid_user_name(std::string_view user);

/// Issues a token for `user` with `role`, valid for `valid_days` days (nullopt: until revoked).
/// @throws fftune::InvalidArgument("user") for a user name that is empty, longer than 64 or has
///         characters other than letters, digits and . _ @ -; ("valid_days") outside 1 … 36500.
IssuedToken issue_token(storage::Repository& repo, const std::string& user, Role role, std::optional<int> valid_days,
                        const std::string& created_by);

/// "revoked", "expired" (expires_at ≤ now, an ISO 8601 UTC time) or "active".
std::string_view token_status(const storage::TokenRecord& token, const std::string& now);

/// Why a presented token was not accepted. The client sees only that it is invalid (never which
/// of these): the reason goes to the log.
enum class TokenRejection { kMalformed, kUnknown, kWrongSecret, kRevoked, kExpired };
std::string_view rejection_reason(TokenRejection rejection);

struct TokenCheck {
  std::optional<Principal> principal;  ///< set when accepted
  TokenRejection rejection = TokenRejection::kMalformed;
  std::string key_id;  ///< the key id the token names, when it has the form
};

/// Checks a presented token against the stored record (one repository read). `now` is an
/// ISO 8601 UTC time (storage::system_clock_utc_iso8601()) to compare expiry with.
TokenCheck verify_token(storage::Repository& repo, std::string_view token, const std::string& now);

/// The key id of a token text, if it has the token form.
std::optional<std::string> token_key_id(std::string_view token);

}  // namespace fftune::server
