#pragma once
// Base64url (RFC 4648 section 5: '-' and '_' for '+' and '/'), as bearer tokens and the service's
// paging cursors spell bytes in URLs and headers.

#include <optional>
#include <string>
#include <string_view>

namespace motionkb {

// `bytes` in base64url without padding ("=" would need escaping in a query string).
std::string Base64UrlEncode(std::string_view bytes);

// The bytes `text` spells, with or without padding; nullopt when it is no base64url: a character
// outside the alphabet, '=' anywhere but at the end or more of it than the length needs, or a
// length no encoding has (4k + 1 characters). Bits left over after the last whole byte are
// ignored, as RFC 4648 allows.
std::optional<std::string> Base64UrlDecode(std::string_view text);

}  // namespace motionkb
