#pragma once
/// @file
/// Checks of the records a caller hands to a repository, and the texts of the errors every backend
/// raises, shared by the SQLite and PostgreSQL backends so that both refuse the same input with the
/// same message. No SQL here: what needs the database (does axis N exist?) stays in the backends,
/// which only word their errors through these functions.

#include <string>

#include "storage/records.h"

namespace fftune::storage {

/// @throws fftune::InvalidArgument("key_id" / "user" / "salt_hex" / "hash_hex") if one is empty (a
///         token without them could never be looked up or checked).
void require_valid_token(const NewToken& token);

/// "token key_id "K" already exists (token not stored)".
std::string token_exists_message(const std::string& key_id);

}  // namespace fftune::storage
