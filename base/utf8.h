#pragma once
// The library's one rule for text: every string it stores (names, group paths, tags,
// descriptions, joint names, source paths, token names) is valid UTF-8. Text a person typed is
// checked and refused naming the field and the byte; text the file system gave us (a file's
// stem or path, which Linux does not require to be UTF-8) is made valid by reading each byte
// of an invalid sequence as ISO-8859-1, so `café.bvh` written in Latin-1 still imports as
// "café". `motionkb repair` applies the same reading to rows stored before the rule.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "base/status.h"

namespace motionkb {

// The offset of the first byte that does not start a well-formed UTF-8 sequence (RFC 3629:
// no overlong forms, no surrogates, nothing above U+10FFFF), or nullopt when `text` is valid.
std::optional<size_t> InvalidUtf8Offset(std::string_view text);

// InvalidArgument "WHAT is not valid UTF-8 (byte N is 0xFF)" unless `text` is valid; `what`
// names the field ("clip name", "tag 'style'", "joint 3 name").
Status CheckUtf8(std::string_view text, std::string_view what);

// `text` with every byte of an invalid sequence read as ISO-8859-1 (U+0080..U+00FF); valid
// sequences are kept. Returns `text` unchanged when it is valid.
std::string Utf8FromLatin1Bytes(std::string_view text);

// `text` for an error message: invalid bytes shown as \xHH, so a message is always valid UTF-8.
std::string QuoteForMessage(std::string_view text);

}  // namespace motionkb
