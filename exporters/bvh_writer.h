#pragma once
// BVH export: a stored clip back to BVH text (rules in docs/bvh.md).

#include <string>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/euler.h"
#include "motion/skeleton.h"

namespace motionkb {

struct BvhExportOptions {
  EulerOrder rotation_order = EulerOrder::kZXY;  // the order of every joint's rotation channels
  // Metres per written unit; 0 writes the units the skeleton was imported in.
  float scale = 0.0f;
};

// Writes the skeleton (joints depth-first, end sites inside their joint) and every frame.
// The root always has position channels; other joints get them when the clip animates
// joint translations. Values are written with the shortest text that reads back as the
// same float.
Status WriteBvh(const Skeleton& skeleton, const Clip& clip, const BvhExportOptions& options,
                std::string& out);

}  // namespace motionkb
