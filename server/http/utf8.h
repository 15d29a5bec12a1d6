#pragma once
/// @file
/// UTF-8 checks for text that reaches a client: request paths (percent-decoded to any byte)
/// and text pages (HTML, CSV) that echo what a client sent.

#include <string>
#include <string_view>

namespace fftune::server {

/// True if `text` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, ≤ U+10FFFF).
bool is_valid_utf8(std::string_view text);

/// `text` with every ill-formed sequence replaced by U+FFFD (as a browser shows it); well-formed
/// text is returned unchanged.
std::string repaired_utf8(std::string_view text);

}  // namespace fftune::server
