#include "storage/common/record_checks.h"

#include "core/common/error.h"

namespace fftune::storage {

void require_valid_token(const NewToken& token) {
  FFTUNE_CHECK_ARG(!token.key_id.empty(), "key_id", "must not be empty");
  FFTUNE_CHECK_ARG(!token.user.empty(), "user", "must not be empty");
  FFTUNE_CHECK_ARG(!token.salt_hex.empty(), "salt_hex", "must not be empty");
  FFTUNE_CHECK_ARG(!token.hash_hex.empty(), "hash_hex", "must not be empty");
}

std::string token_exists_message(const std::string& key_id) {
  return "token key_id \"" + key_id + "\" already exists (token not stored)";
}

}  // namespace fftune::storage
