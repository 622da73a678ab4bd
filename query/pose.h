#pragma once
// Poses, sampling and blending: stateless jobs over caller-owned spans, ozz-animation style.
// Nothing here allocates; a caller keeps its buffers and reuses them every frame.
// Thread safety: each function may run concurrently on distinct output spans.

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <span>

#include "base/status.h"
#include "motion/clip.h"

namespace motionkb {

// One pose of a skeleton in local space: the root's world position, each joint's rotation
// local to its parent, and each joint's local translation (the skeleton's offsets unless the
// clip animates translations). Spans are sized joint_count. Entry 0 of translations is not
// read by BlendPoses; SamplePose writes the root position there, so a sampled pose's spans
// feed motion/forward_kinematics.h LocalToWorld directly.
struct PoseView {
  glm::vec3 root_position{0.0f};
  std::span<const glm::quat> rotations;
  std::span<const glm::vec3> translations;  // may be empty: the skeleton's offsets
};

struct PoseSpan {
  glm::vec3* root_position = nullptr;  // one value
  std::span<glm::quat> rotations;      // joint_count
  std::span<glm::vec3> translations;   // joint_count, or empty to skip translations
};

enum class TimeWrap {
  kClamp,  // t before 0 is frame 0, after the end the last frame
  kLoop,   // t wraps modulo the clip's duration (the last frame is the first again)
};

// Shortest-arc spherical interpolation of unit quaternions, a -> b as alpha goes 0 -> 1,
// without acos: nlerp with a cubic time correction (Zeux Kapoulkine's "onlerp" fit) when the
// two are less than 120 degrees apart, an exact slerp beyond. Within 1e-4 rad of exact slerp
// for every pair (tests/unit/query/pose_test.cpp measures it); alpha 0 gives a and 1 gives b
// (possibly negated to b's shortest-arc sign).
glm::quat FastSlerp(const glm::quat& a, const glm::quat& b, float alpha);

// The pose at time t seconds: rotations slerped (shortest arc, FastSlerp) between the two
// nearest frames, positions and translations lerped. A t within 1e-6 frames of a frame time
// gives that frame's values bit for bit. out.translations, when not empty, gets the clip's
// translations (or the skeleton's offsets) with the root position in entry 0.
// kInvalidArgument when spans are the wrong size, out.root_position is null, t is not finite,
// the clip has no frames or its joint count is not the skeleton's. With kLoop the root
// position continues across cycles: each whole cycle adds (last root position - first root
// position); rotations and translations wrap.
Status SamplePose(const Clip& clip, const Skeleton& skeleton, double t, TimeWrap wrap,
                  PoseSpan out);

// Weighted blend of N poses: rotations by normalised quaternion averaging with every
// quaternion first brought into the hemisphere of the most heavily weighted pose's rotation
// of that joint (the first on ties; so q and -q blend to q's rotation), positions and
// translations by weighted mean. Weights must be finite and >= 0 with a positive sum (they
// are normalised); weights.size() == poses.size() >= 1. `joint_weights`, when not empty, holds
// poses.size() * joint_count finite multipliers >= 0 (pose-major: [pose * joint_count +
// joint]): a layered blend, e.g. legs from pose 0 and upper body from pose 1; a joint whose
// multiplied weights sum to 0 takes pose 0's value. The root position uses the root joint's
// (joint 0's) weights. joint_count is out.rotations.size(); every pose's rotations hold that
// many. out.translations, when not empty, needs every pose's translations (entry 0 is set to
// the blended root position). kInvalidArgument naming the pose, joint or span otherwise.
// The result is within float rounding of normalize(sum w_i q_i); for far-apart rotations this
// is not the geodesic (slerp) average, which two-pose blends can get from FastSlerp.
Status BlendPoses(std::span<const PoseView> poses, std::span<const float> weights,
                  std::span<const float> joint_weights, PoseSpan out);

}  // namespace motionkb
