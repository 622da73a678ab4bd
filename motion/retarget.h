#pragma once
// Carrying a clip from one skeleton record onto another of the same joints (Skeleton::
// SameJoints): two performers of one rig, whose rest offsets differ. Rotations are kept (both
// rigs bend the same joints); the target's offsets win; lengths the clip animates itself are
// brought to the target's proportions, so that its feet land where its legs can reach.

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// `clip` (frames of `from`) as frames of `to`: rotations as they are; the root path and, under
// a static root, the motion root's (the feet's pelvis) translation scaled by LegLengthRatio
// (motion/skeleton_measures.h; heights wholly, the floor-plane path about its first frame, so the
// clip starts where it did); every other animated joint translation scaled by the ratio of the two
// rest offsets' lengths (the bone keeps the direction the clip gives it and takes the target's
// length; a joint of no rest length in `from` is moved by the offsets' difference instead).
// skeleton_id becomes to.id. kInvalidArgument when the skeletons do not have the same joints
// (naming both), or the clip does not fit `from`.
Result<Clip> CarryClipOnto(const Clip& clip, const Skeleton& from, const Skeleton& to);

}  // namespace motionkb
