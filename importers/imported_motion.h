#pragma once
// What an importer hands to the library: a skeleton and one clip of it (or several clips of
// it), in canonical units (metres, Y up) and not yet stored (ids are 0).

#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

enum class UpAxis { kY, kZ };

struct ImportedMotion {
  Skeleton skeleton;
  Clip clip;
  bool scale_detected = false;  // true when unit_scale came from the rest pose, not a flag
  // The unit chosen for it (the skeleton's unit_scale), by name ("cm", "CMU unit").
  std::string unit;
  std::vector<std::string> notes;  // what the reader chose, one sentence each (a unit warning)
};

// A skeleton and every clip a file holds of it (a glTF file: one clip per animation).
struct ImportedMotions {
  Skeleton skeleton;
  std::vector<Clip> clips;         // in the file's order; names unique within the file
  std::vector<std::string> notes;  // what the reader chose or ignored, one sentence each
};

}  // namespace motionkb
