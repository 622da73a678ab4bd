#pragma once
// Carrying a clip from one skeleton record onto another of the same joints (Skeleton::
// SameJoints): two performers of one rig, whose rest offsets differ. Rotations are kept (both
// rigs bend the same joints); the target's offsets win; lengths the clip animates itself are
// brought to the target's proportions, so that its feet land where its legs can reach.

#include "base/status.h"
#include "motion/clip.h"
#include "motion/feet.h"
#include "motion/skeleton.h"

namespace motionkb {

// The rest pose's leg length: the pelvis-to-foot chains' offsets summed (hip offset, thigh,
// shank), both legs averaged; 0 when `feet` are not found. In the skeleton's units.
double RestLegLength(const Skeleton& skeleton, const SkeletonFeet& feet);
// The rest pose's largest extent along an axis over joints and end sites (rest rotations are
// identity): a standing body's height, or a T-pose's span, which is about the same. In the
// skeleton's units. `top` > 0 measures that joint and the joints below it only (the body
// below a pelvis, without a static root placed elsewhere above it).
double RestHeight(const Skeleton& skeleton, int top = 0);

// How much longer the legs of `to` are than those of `from` (the pelvis-to-foot chains of
// motion/feet.h, both legs averaged); without recognisable feet the ratio of the rest poses'
// heights (largest extent of joints and end sites); 1 when either measure is zero. The two
// skeletons have the same joints.
double LegLengthRatio(const Skeleton& from, const Skeleton& to);

// `clip` (frames of `from`) as frames of `to`: rotations as they are; the root path and, under
// a static root, the motion root's (the feet's pelvis) translation scaled by LegLengthRatio
// (heights wholly, the floor-plane path about its first frame, so the clip starts where it
// did); every other animated joint translation scaled by the ratio of the two rest offsets'
// lengths (the bone keeps the direction the clip gives it and takes the target's length; a
// joint of no rest length in `from` is moved by the offsets' difference instead). skeleton_id
// becomes to.id. kInvalidArgument when the skeletons do not have the same joints (naming both), or
// the clip does not fit `from`.
Result<Clip> CarryClipOnto(const Clip& clip, const Skeleton& from, const Skeleton& to);

}  // namespace motionkb
