#include "base/utf8.h"

#include <cstdint>

namespace motionkb {
namespace {

// The length of the well-formed sequence at text[i], or 0 when none starts there.
size_t SequenceLength(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<uint8_t>(text[k]); };
  const uint8_t lead = byte(i);
  if (lead < 0x80) return 1;
  size_t length = 0;
  uint8_t low = 0x80, high = 0xBF;  // the allowed range of the second byte (RFC 3629 table)
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;   // overlong
    if (lead == 0xED) high = 0x9F;  // surrogates
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;   // overlong
    if (lead == 0xF4) high = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (size_t k = 2; k < length; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return length;
}

constexpr char kHex[] = "0123456789ABCDEF";

}  // namespace

std::optional<size_t> InvalidUtf8Offset(std::string_view text) {
  for (size_t i = 0; i < text.size();) {
    const size_t length = SequenceLength(text, i);
    if (length == 0) return i;
    i += length;
  }
  return std::nullopt;
}

Status CheckUtf8(std::string_view text, std::string_view what) {
  const auto offset = InvalidUtf8Offset(text);
  if (!offset) return Status::Ok();
  const auto bad = static_cast<uint8_t>(text[*offset]);
  std::string message(what);
  message += " is not valid UTF-8 (byte ";
  message += std::to_string(*offset);
  message += " is 0x";
  message += kHex[bad >> 4];
  message += kHex[bad & 0xF];
  message += ')';
  return Status::InvalidArgument(std::move(message));
}

namespace {

// `text` with each byte of an invalid sequence replaced by what `replace` appends for it.
template <class Replace>
std::string ReplaceInvalid(std::string_view text, Replace replace) {
  std::string out;
  out.reserve(text.size() + text.size() / 2);
  for (size_t i = 0; i < text.size();) {
    const size_t length = SequenceLength(text, i);
    if (length > 0) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      replace(static_cast<uint8_t>(text[i]), out);
      ++i;
    }
  }
  return out;
}

}  // namespace

std::string Utf8FromLatin1Bytes(std::string_view text) {
  if (!InvalidUtf8Offset(text)) return std::string(text);
  // An invalid byte is >= 0x80 (ASCII is always well formed): U+0080..U+00FF in two bytes.
  return ReplaceInvalid(text, [](uint8_t b, std::string& out) {
    out += static_cast<char>(0xC0 | (b >> 6));
    out += static_cast<char>(0x80 | (b & 0x3F));
  });
}

std::string QuoteForMessage(std::string_view text) {
  if (!InvalidUtf8Offset(text)) return std::string(text);
  return ReplaceInvalid(text, [](uint8_t b, std::string& out) {
    out += "\\x";
    out += kHex[b >> 4];
    out += kHex[b & 0xF];
  });
}

}  // namespace motionkb
