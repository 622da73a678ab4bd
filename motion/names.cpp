#include "motion/names.h"

#include "base/utf8.h"

namespace motionkb {
namespace {

bool IsControl(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

// The rules a clip name and a group segment share; `what` names the thing in messages.
Status CheckNameText(std::string_view name, const std::string& what) {
  if (name.empty()) return Status::InvalidArgument(what + " is empty");
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(name, what));
  if (name.size() > kMaxNameBytes) {
    return Status::InvalidArgument(what + " '" + std::string(name.substr(0, 40)) + "...' has " +
                                   std::to_string(name.size()) + " bytes; at most " +
                                   std::to_string(kMaxNameBytes) + " are allowed");
  }
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (IsControl(c)) {
      return Status::InvalidArgument(what + " '" + QuoteForMessage(name) +
                                     "' has a control character at byte " + std::to_string(i));
    }
    if (c == '/' || c == '\\') {
      return Status::InvalidArgument(what + " '" + std::string(name) + "' has a '" +
                                     std::string(1, c) + "' at byte " + std::to_string(i) +
                                     " (names may not hold path separators)");
    }
  }
  if (name == "." || name == "..") {
    return Status::InvalidArgument(what + " may not be '" + std::string(name) + "'");
  }
  return Status::Ok();
}

}  // namespace

Status CheckClipName(std::string_view name) {
  MOTIONKB_RETURN_IF_ERROR(CheckNameText(name, "clip name"));
  if (name.front() == '#') {
    return Status::InvalidArgument("clip name '" + std::string(name) +
                                   "' starts with '#', which names clips by id");
  }
  return Status::Ok();
}

Status CheckSkeletonName(std::string_view name) {
  MOTIONKB_RETURN_IF_ERROR(CheckNameText(name, "skeleton name"));
  if (name.front() == '#') {
    return Status::InvalidArgument("skeleton name '" + std::string(name) +
                                   "' starts with '#', which names skeletons by id");
  }
  return Status::Ok();
}

Status CheckGroupSegment(std::string_view segment, std::string_view path) {
  if (segment.empty()) {
    return Status::InvalidArgument("group path '" + QuoteForMessage(path) +
                                   "' has an empty segment");
  }
  return CheckNameText(segment, "group path '" + QuoteForMessage(path) + "': segment");
}

Status CheckTag(std::string_view key, std::string_view value) {
  if (key.empty()) return Status::InvalidArgument("tag key is empty");
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(key, "tag key"));
  const std::string quoted_key(key);
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(value, "tag '" + quoted_key + "' value"));
  if (key.size() > kMaxTagBytes || value.size() > kMaxTagBytes) {
    return Status::InvalidArgument("tag '" + quoted_key.substr(0, 40) + "' is longer than " +
                                   std::to_string(kMaxTagBytes) + " bytes");
  }
  for (char c : key) {
    if (c == '=' || static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) {
      return Status::InvalidArgument("tag key '" + quoted_key +
                                     "' may not contain '=', white space or control characters");
    }
  }
  for (char c : value) {
    if (IsControl(c)) {
      return Status::InvalidArgument("tag '" + quoted_key +
                                     "' has a control character in its value");
    }
  }
  return Status::Ok();
}

Status CheckDescription(std::string_view text, std::string_view what) {
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(text, what));
  if (text.size() > kMaxDescriptionBytes) {
    return Status::InvalidArgument(std::string(what) + " has " + std::to_string(text.size()) +
                                   " bytes; at most " + std::to_string(kMaxDescriptionBytes) +
                                   " are allowed");
  }
  for (size_t i = 0; i < text.size(); ++i) {
    if (IsControl(text[i]) && text[i] != '\n' && text[i] != '\t') {
      return Status::InvalidArgument(std::string(what) + " has a control character at byte " +
                                     std::to_string(i));
    }
  }
  return Status::Ok();
}

std::string SafeFileStem(std::string_view name) {
  std::string valid = Utf8FromLatin1Bytes(name);
  std::string out;
  out.reserve(valid.size());
  for (char c : valid) out += (IsControl(c) || c == '/' || c == '\\' || c == '"') ? '_' : c;
  while (!out.empty() && out.front() == '.') out.front() = '_';  // no ".", "..", hidden files
  if (out.size() > kMaxNameBytes) {
    size_t cut = kMaxNameBytes;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
    out.resize(cut);
  }
  if (out.empty()) out = "clip";
  return out;
}

}  // namespace motionkb
