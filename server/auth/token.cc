#include "server/auth/token.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <array>
#include <chrono>
#include <stdexcept>

#include "core/common/error.h"
#include "storage/clock.h"

namespace fftune::server {
namespace {

constexpr std::string_view kPrefix = "fftune_";
constexpr std::size_t kKeyIdBytes = 6;
constexpr std::size_t kSecretBytes = 32;
constexpr std::size_t kSaltBytes = 16;

std::string to_hex(const unsigned char* bytes, std::size_t count) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * count);
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(kDigits[bytes[i] >> 4]);
    out.push_back(kDigits[bytes[i] & 15]);
  }
  return out;
}

std::string random_hex(std::size_t bytes) {
  std::vector<unsigned char> buffer(bytes);
  if (RAND_bytes(buffer.data(), static_cast<int>(bytes)) != 1) throw std::runtime_error("OpenSSL RAND_bytes failed: no entropy for a token");
  return to_hex(buffer.data(), buffer.size());
}

bool is_lower_hex(std::string_view text) {
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::vector<unsigned char> from_hex(std::string_view hex) {
  std::vector<unsigned char> out(hex.size() / 2);
  auto nibble = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<unsigned char>(nibble(hex[2 * i]) << 4 | nibble(hex[2 * i + 1]));
  return out;
}

/// SHA-256(salt ‖ secret) as lower-case hex.
std::string salted_hash(const std::string& salt_hex, std::string_view secret) {
  const std::vector<unsigned char> salt = from_hex(salt_hex);
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  const bool ok = ctx != nullptr && EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) == 1 &&
                  EVP_DigestUpdate(ctx, salt.data(), salt.size()) == 1 && EVP_DigestUpdate(ctx, secret.data(), secret.size()) == 1 &&
                  EVP_DigestFinal_ex(ctx, digest.data(), &length) == 1;
  EVP_MD_CTX_free(ctx);
  if (!ok) throw std::runtime_error("OpenSSL SHA-256 failed");
  return to_hex(digest.data(), length);
}

struct TokenParts {
  std::string_view key_id;
  std::string_view secret;
};

std::optional<TokenParts> split_token(std::string_view token) {
  if (!token.starts_with(kPrefix)) return std::nullopt;
  token.remove_prefix(kPrefix.size());
  if (token.size() != 2 * kKeyIdBytes + 1 + 2 * kSecretBytes || token[2 * kKeyIdBytes] != '_') return std::nullopt;
  TokenParts parts{token.substr(0, 2 * kKeyIdBytes), token.substr(2 * kKeyIdBytes + 1)};
  if (!is_lower_hex(parts.key_id) || !is_lower_hex(parts.secret)) return std::nullopt;
  return parts;
}


}  // namespace

bool is_valid_user_name(std::string_view user) {
  if (user.empty() || user.size() > 64) return false;
  for (char c : user) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '@' || c == '-';
    if (!ok) return false;
  }
  return true;
}

IssuedToken issue_token(storage::Repository& repo, const std::string& user, Role role, std::optional<int> valid_days,
                        const std::string& created_by) {
  FFTUNE_CHECK_ARG(is_valid_user_name(user), "user",
                   "a user name has 1 … 64 characters, only letters, digits and . _ @ - (got \"" + user + "\")");
  if (valid_days) {
    FFTUNE_CHECK_ARG(*valid_days >= 1 && *valid_days <= 36500, "valid_days", "must be 1 … 36500 days (got " + std::to_string(*valid_days) + ")");
  }
  storage::NewToken record;
  record.key_id = random_hex(kKeyIdBytes);
  record.user = user;
  record.role = std::string(role_name(role));
  record.salt_hex = random_hex(kSaltBytes);
  const std::string secret = random_hex(kSecretBytes);
  record.hash_hex = salted_hash(record.salt_hex, secret);
  if (valid_days) record.expires_at = storage::format_utc_iso8601(std::chrono::system_clock::now() + std::chrono::hours(24) * *valid_days);
  record.created_by = created_by;
  IssuedToken issued;
  issued.record = repo.create_token(record);
  issued.token = std::string(kPrefix) + record.key_id + "_" + secret;
  return issued;
}

std::string_view token_status(const storage::TokenRecord& token, const std::string& now) {
  if (!token.revoked_at.empty()) return "revoked";
  if (!token.expires_at.empty() && token.expires_at <= now) return "expired";
  return "active";
}

std::string_view rejection_reason(TokenRejection rejection) {
  switch (rejection) {
    case TokenRejection::kMalformed: return "not of the form fftune_<12 hex>_<64 hex>";
    case TokenRejection::kUnknown: return "no such key id";
    case TokenRejection::kWrongSecret: return "wrong secret for the key id";
    case TokenRejection::kRevoked: return "revoked";
    case TokenRejection::kExpired: return "expired";
  }
  return "invalid";
}

std::optional<std::string> token_key_id(std::string_view token) {
  const std::optional<TokenParts> parts = split_token(token);
  if (!parts) return std::nullopt;
  return std::string(parts->key_id);
}

TokenCheck verify_token(storage::Repository& repo, std::string_view token, const std::string& now) {
  TokenCheck check;
  const std::optional<TokenParts> parts = split_token(token);
  if (!parts) return check;
  check.key_id = std::string(parts->key_id);
  const std::optional<storage::TokenRecord> record = repo.get_token(check.key_id);
  if (!record) {
    check.rejection = TokenRejection::kUnknown;
    return check;
  }
  const std::string hash = salted_hash(record->salt_hex, parts->secret);
  if (hash.size() != record->hash_hex.size() || CRYPTO_memcmp(hash.data(), record->hash_hex.data(), hash.size()) != 0) {
    check.rejection = TokenRejection::kWrongSecret;
    return check;
  }
  if (const std::string_view status = token_status(*record, now); status != "active") {
    check.rejection = status == "revoked" ? TokenRejection::kRevoked : TokenRejection::kExpired;
    return check;
  }
  const std::optional<Role> role = parse_role(record->role);
  if (!role) {
    check.rejection = TokenRejection::kMalformed;
    return check;
  }
  check.principal = Principal{record->user, *role};
  return check;
}

}  // namespace fftune::server
