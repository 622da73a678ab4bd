#include "app/tag_clips.h"

namespace motionkb {

Result<std::pair<std::string, std::string>> ParseTag(const std::string& text) {
  const size_t eq = text.find('=');
  std::string key = text.substr(0, eq);
  std::string value = eq == std::string::npos ? "" : text.substr(eq + 1);
  if (key.empty()) return Status::InvalidArgument("tag '" + text + "' has no key (use key=value)");
  return std::make_pair(std::move(key), std::move(value));
}

Result<std::map<std::string, std::string>> ParseTags(const std::vector<std::string>& texts) {
  std::map<std::string, std::string> out;
  for (const std::string& text : texts) {
    auto tag = ParseTag(text);
    if (!tag.ok()) return tag.status();
    out[tag->first] = tag->second;
  }
  return out;
}

Result<ClipInfo> TagClip(Library& library, const std::string& clip,
                         const std::map<std::string, std::string>& set,
                         const std::vector<std::string>& remove) {
  auto info = library.FindClip(clip);
  if (!info.ok()) return info.status();
  MOTIONKB_RETURN_IF_ERROR(library.UpdateTags(info->id, set, remove));
  return library.GetClipInfo(info->id);
}

}  // namespace motionkb
