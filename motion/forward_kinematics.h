#pragma once
// Forward kinematics: local joint transforms to world transforms.
// Stateless functions over caller-owned spans; nothing allocates, so they suit per-frame use.
// Thread safety: safe to call concurrently on distinct output spans.

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <span>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// A rigid transform: x' = rotation * x + position.
struct JointTransform {
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 position{0.0f};
};

// World transforms of one pose. parents[j] < j (or -1 for j == 0); all spans hold one entry
// per joint. local_translations[0] is the root's world position.
void LocalToWorld(std::span<const int> parents, std::span<const glm::quat> local_rotations,
                  std::span<const glm::vec3> local_translations, std::span<JointTransform> world);

// World transforms of every joint at `frame`; world.size() must equal the joint count.
Status ComputeWorldPose(const Skeleton& skeleton, const Clip& clip, int frame,
                        std::span<JointTransform> world);

// World transforms of every frame: world[frame * joint_count + joint]; world.size() must be
// frame_count * joint_count.
Status ComputeWorldPoses(const Skeleton& skeleton, const Clip& clip,
                         std::span<JointTransform> world);

}  // namespace motionkb
