#pragma once
// A mannequin generated from a skeleton, built with OpenMesh: a tapered eight-sided solid per
// bone (from a joint to each child joint and end site) and a small ball at each joint that has
// a bone, every vertex rigidly bound to one joint, normals from OpenMesh. Bones to joints whose
// translation is animated are left out: a rigid solid could not follow them (Bandai's
// joint_Root -> Hips, which carries the walk, is one).

#include <span>

#include "base/status.h"
#include "exporters/body_mesh.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct MannequinOptions {
  float radius_per_length = 0.16f;  // a bone's radius at its joint, as a share of its length
  float min_radius = 0.008f;        // metres
  float max_radius = 0.06f;         // metres
  float tip_ratio = 0.55f;          // the radius at the far end as a share of the near one
  int sides = 8;                    // faces around each bone, 3 or more
  // A joint whose local translation moves more than this (metres) in any clip gets no bone.
  float moving_tolerance = 0.001f;
};

// The mannequin of `skeleton` in its rest pose; `clips` (of this skeleton) say which joints
// move. Fails when the skeleton has no bone long enough to draw (1 mm).
Result<BodyMesh> BuildMannequin(const Skeleton& skeleton, std::span<const Clip* const> clips,
                                const MannequinOptions& options = {});

}  // namespace motionkb
