#pragma once
// Foot planting (docs/blending.md): during each contact the foot's planted point — the ankle
// while the heel is down, the toe (ball) once the heel has lifted, the points whose travel
// query/motion_quality.h measures as skate — is moved to a floor-plane target by two-bone IK
// (hip, knee, ankle), keeping the ankle's world rotation and every height, the knee no faster
// than the clip's own plus a limit (PlantOptions::max_knee_step); the correction fades in and
// out over a few frames around the contact. Phase-aligned blending
// (query/locomotion_blend.h), transitions (query/transition.h) and retiming (query/retime.h)
// all plant feet with this one job.

#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/feet.h"
#include "motion/forward_kinematics.h"
#include "motion/skeleton.h"

namespace motionkb {

// One contact to plant.
struct PlantContact {
  Side foot = Side::kLeft;
  int first = 0;  // frames first..last of the clip
  int last = 0;
  // The first frame planted by the toe (the frames before it by the ankle). -1: where the heel
  // lifts in the clip itself (HeelLiftFrame); last + 1: the ankle throughout. Without a toe
  // joint the ankle plants every frame.
  int toe_from = -1;
  // Floor positions (x, z) of the planted point, one per frame first..last: the ankle's before
  // toe_from, the toe's from it. Empty: the point is held still at the weighted mean over the
  // contact of where it would have to be for no correction at each frame.
  std::vector<glm::vec2> targets;
  // Weights (>= 0, positive sum) of frames first..last in that mean; empty: all equal.
  std::vector<float> weights;
};

struct PlantOptions {
  int ramp_frames = 3;       // the correction fades in over this many frames before a contact
                             // and out over as many after it, linearly
  float heel_lift = 0.012f;  // x leg length (hip to ankle): how far the ankle rises above its
                             // lowest point in the contact before the heel counts as lifted
  // How much faster than the clip's own knee a planted knee may bend or straighten: per frame,
  // the corrected knee angle moves by at most the source knee's step plus this (radians; 0:
  // unlimited). Near full extension a few millimetres of target straighten the knee by
  // degrees in one frame (the two-bone IK's singular point: a leg reaching back straight as
  // the toe lands); held to this pace, the planted point falls short by what the limit holds
  // back, on those frames only. 5 degrees: the bound docs/locomotion.md judges joint steps by.
  float max_knee_step = 0.0873f;
};

// The first of frames first..last at which the heel has lifted: after the frame where the ankle
// is lowest, the first whose height is more than `lift` metres above that lowest height;
// last + 1 when there is none. `ankle_heights` is indexed by frame.
int HeelLiftFrame(std::span<const float> ankle_heights, int first, int last, float lift);

// HeelLiftFrame of a contact of `leg` in posed frames (`world`: [frame * joints + joint], the
// frames first..last at least), with lift = heel_lift x the leg's hip-to-ankle length (through
// the knee) at `first`. last + 1 when the leg has no toe.
int ContactHeelLift(const Skeleton& skeleton, const LegJoints& leg,
                    std::span<const JointTransform> world, int first, int last, float heel_lift);

// Plants `clip`'s feet during `contacts`: per frame, only the hip and knee local rotations of
// the contact's leg change (the ankle's local rotation follows so that its world rotation
// stays); nothing else. A leg whose ankle's parent (the knee) is not a child of its hip is left
// alone. kInvalidArgument naming the contact when its frames are outside the clip, its toe_from
// is before its first frame, or its targets or weights are not one per frame (or the weights
// are negative or sum to 0); when the feet are not found, the clip does not fit the skeleton,
// or an option is negative.
Status PlantFeet(const Skeleton& skeleton, const SkeletonFeet& feet,
                 std::span<const PlantContact> contacts, const PlantOptions& options, Clip* clip);

}  // namespace motionkb
