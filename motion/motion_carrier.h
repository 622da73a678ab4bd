#pragma once
// The motion carrier: the joint that carries a clip's travel through the world.
//
// Usually that is joint 0. Some rigs keep joint 0 still and move a child instead (the Bandai
// rig's `joint_Root` stays at the origin while `Hips` below it walks away). Jobs that move
// root motion (re-align, blend, loop, measure it) must act on the carrier: acting on a static
// joint 0 drags it metres away from the body and leaves the carrier's local values, which then
// hold the whole world transform, to be blended as if they were a pose.
//
// The carrier is the highest joint on the path from joint 0 towards the pelvis (motion/feet.h;
// without one, down through joints that have a single child joint) whose local values
// change over the clip: every joint above it is static. A clip in which nothing on the path
// moves is carried by the end of the path (the pelvis); one whose joint 0 moves by joint 0.
//
// Jobs use it in lifted form: LiftCarrier moves the carrier's world transform into joint 0
// (the joints from 0 down to the carrier then hold identity), so the clip has ordinary root
// motion and the job needs no other change; LowerCarrier puts the static joints back at a
// reference clip's values and gives the carrier the local transform that keeps its world
// transform. A clip carried by joint 0 is unchanged by both.

#include <span>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/forward_kinematics.h"
#include "motion/skeleton.h"

namespace motionkb {

// A joint is static over a clip when its local translation stays within this many metres and
// its local rotation within kStaticRadians of frame 0's.
inline constexpr float kStaticMetres = 1e-4f;
inline constexpr float kStaticRadians = 1e-3f;

// The carrier of `clip`, with `pelvis` the feet's pelvis (-1 when unknown). The clip's shape
// must fit the skeleton (Clip::Validate); a clip without frames is carried by joint 0.
int FindMotionCarrier(const Skeleton& skeleton, const Clip& clip, int pelvis);

// The carrier that serves every clip of one job together: the highest of their carriers
// (they lie on one path), so a clip that moves joint 0 keeps its root motion there.
int CommonMotionCarrier(const Skeleton& skeleton, std::span<const Clip* const> clips, int pelvis);

// World transform of `carrier` at `frame` (the chain from joint 0 only).
JointTransform CarrierWorld(const Skeleton& skeleton, const Clip& clip, int frame, int carrier);

// The clip with the carrier's world transform in joint 0 (root_positions and rotation 0) and
// identity local values on the path from joint 0 down to the carrier; the result always has
// translations. Joints below the carrier keep their world transforms; joints hanging off the
// static joints above it (none on common rigs) move with the carrier. A copy when carrier == 0.
Clip LiftCarrier(const Skeleton& skeleton, const Clip& clip, int carrier);

// Undoes LiftCarrier on `lifted`, in place: the joints above the carrier take `reference`'s
// values at frame 0 (the static joints of the source the job wrote for), with joint 0 moved by
// `placement` (the rigid move the job gave the source's motion, so a static root keeps its
// place relative to the body: identity when the job kept the source's place), and the carrier
// the local transform that keeps its world transform; quaternion signs stay continuous. No
// change when carrier == 0. kInvalidArgument when a clip does not fit the skeleton.
Status LowerCarrier(const Skeleton& skeleton, const Clip& reference, int carrier, Clip* lifted,
                    const JointTransform& placement = {});

}  // namespace motionkb
