#pragma once
// Variants of a take that the motion jobs were not tuned on (issue "Motion that holds up on
// data nobody tuned for"): the same motion rotated about the vertical axis and moved, carried
// by a child of a static root, in other units, with other joint names, or on a performer of
// other proportions. Each returns a new skeleton and clip; the input is not changed.
//
// Conventions as everywhere: metres, radians, Y up, positive angle turns left (about +Y).

#include <functional>
#include <glm/vec3.hpp>
#include <string>

#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb::testing {

struct ClipVariant {
  Skeleton skeleton;
  Clip clip;
};

// The whole motion turned by `radians` about the vertical axis through the world origin, then
// moved by `translation` (metres): a take recorded crossing the room another way.
ClipVariant RotatedAboutVertical(const Skeleton& skeleton, const Clip& clip, double radians,
                                 glm::vec3 translation = glm::vec3(0.0f));

// The same world motion as RotatedAboutVertical, but written as a capture system records a take
// crossing the room another way: the turn lands on `carrier` (the joint that carries the
// motion, e.g. Bandai's `Hips` below the static `joint_Root`: joint 1), its local rotation and
// translation re-expressed under its unchanged ancestors, which must not rotate during the clip
// for the result to be exact (a static root); carrier 0 is RotatedAboutVertical. The clip gets
// per-joint translations when it has none.
ClipVariant RotatedAtCarrier(const Skeleton& skeleton, const Clip& clip, double radians,
                             glm::vec3 translation = glm::vec3(0.0f), int carrier = 1);

// A new joint 0 named `root_name` that never moves, at the world origin, above the old root,
// whose motion becomes a per-frame local translation (Bandai's `joint_Root` above `Hips`).
ClipVariant WithStaticRoot(const Skeleton& skeleton, const Clip& clip,
                           const std::string& root_name = "joint_Root");

// Every length (offsets, end sites, root path, joint translations) times `factor`: the same
// performer measured in other units once stored as metres, another performer of the same
// skeleton (same joints and parents, other offsets: 1.08), a child or a giant.
ClipVariant Scaled(const Skeleton& skeleton, const Clip& clip, double factor);

// Joint names mapped through `rename` (e.g. "Hips" -> "mixamorig:Hips").
ClipVariant RenamedJoints(const Skeleton& skeleton, const Clip& clip,
                          const std::function<std::string(const std::string&)>& rename);

// BVH text of the motion in units of `metres_per_unit` (0.01 for centimetres, kInch for
// inches, kCmuUnit for the CMU database), rotation order ZXY. Defined in clip_variants_bvh.cpp:
// link motionkb_test_variants (with the BVH writer), not motionkb_test_variants_motion.
std::string BvhText(const Skeleton& skeleton, const Clip& clip, double metres_per_unit);

// The CMU motion-capture database's BVH unit: 1/0.45 inch, about 5.64 cm.
inline constexpr double kCmuUnit = 0.0254 / 0.45;
inline constexpr double kInch = 0.0254;
inline constexpr double kFoot = 0.3048;

}  // namespace motionkb::testing
