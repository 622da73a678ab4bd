#pragma once
// Measures of a skeleton's rest pose (rest rotations are identity): its height and leg length,
// and the ratio of two rigs' legs. The BVH reader guesses a file's unit from them
// (importers/bvh_reader.cpp); CarryClipOnto (motion/retarget.h) scales a clip's path by them.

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

}  // namespace motionkb
