#pragma once
// What an importer hands to the library: a skeleton and one clip of it, in canonical units
// (metres, Y up) and not yet stored (ids are 0).

#include <string>

#include "db/clip.h"
#include "db/skeleton.h"

namespace motionkb {

enum class UpAxis { kY, kZ };

struct ImportedMotion {
  Skeleton skeleton;
  Clip clip;
  bool scale_detected = false;  // true when unit_scale came from the rest pose, not a flag
};

}  // namespace motionkb
