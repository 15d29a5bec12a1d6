#pragma once
/// @file
/// postgresql:// URL helpers (no libpqxx here, so that open_repository can name a URL in its
/// messages without the client library's headers). Internal to the PostgreSQL backend.

#include <string>

namespace fftune::storage::postgresql {

/// The URL with its password (user:PASSWORD@ or password=…) replaced by "***", for messages.
std::string redact_url(const std::string& url);

/// The URL with the libpq parameter name=value added as a query parameter, unless the URL already
/// sets name (so that a user's own connect_timeout wins).
std::string with_default_parameter(const std::string& url, const std::string& name, const std::string& value);

}  // namespace fftune::storage::postgresql
