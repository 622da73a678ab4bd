#pragma once
// A stored clip with its record and skeleton, as the clip-making use cases read their inputs.

#include <string>

#include "db/library.h"

namespace motionkb {

struct StoredClip {
  ClipInfo info;
  Clip clip;
  Skeleton skeleton;
};

// The clip `name` (a name or "#id", as Library::FindClip takes it) with its skeleton;
// kNotFound when there is no such clip.
Result<StoredClip> LoadStoredClip(Library& library, const std::string& name);

}  // namespace motionkb
