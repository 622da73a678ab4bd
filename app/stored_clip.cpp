#include "app/stored_clip.h"

#include <utility>

namespace motionkb {

Result<StoredClip> LoadStoredClip(Library& library, const std::string& name) {
  auto info = library.FindClip(name);
  if (!info.ok()) return info.status();
  auto clip = library.ReadClip(info->id);
  if (!clip.ok()) return clip.status();
  auto skeleton = library.GetSkeleton(info->skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  return StoredClip{*info, std::move(clip).value(), std::move(skeleton).value()};
}

}  // namespace motionkb
