#include "motion/forward_kinematics.h"

#include <string>

namespace motionkb {
namespace {

Status CheckShapes(const Skeleton& skeleton, const Clip& clip) {
  if (clip.joint_count != skeleton.joint_count()) {
    return Status::InvalidArgument(
        "clip '" + clip.name + "' has " + std::to_string(clip.joint_count) +
        " joints but the skeleton has " + std::to_string(skeleton.joint_count()));
  }
  return Status::Ok();
}

// One frame, reading the clip's arrays in place (no copies of the local pose).
void WorldPoseOfFrame(const Skeleton& skeleton, const Clip& clip, int frame,
                      JointTransform* world) {
  const int joints = clip.joint_count;
  const size_t base = static_cast<size_t>(frame) * joints;
  const glm::quat* local_rotations = clip.rotations.data() + base;
  const glm::vec3* local_translations =
      clip.has_translations() ? clip.translations.data() + base : nullptr;
  world[0].rotation = local_rotations[0];
  world[0].position = clip.root_positions[frame];
  for (int j = 1; j < joints; ++j) {
    const JointTransform& parent = world[skeleton.joints[j].parent];
    const glm::vec3& t = local_translations ? local_translations[j] : skeleton.joints[j].offset;
    world[j].rotation = parent.rotation * local_rotations[j];
    world[j].position = parent.position + parent.rotation * t;
  }
}

}  // namespace

void LocalToWorld(std::span<const int> parents, std::span<const glm::quat> local_rotations,
                  std::span<const glm::vec3> local_translations, std::span<JointTransform> world) {
  const size_t joints = world.size();
  if (joints == 0) return;
  world[0].rotation = local_rotations[0];
  world[0].position = local_translations[0];
  for (size_t j = 1; j < joints; ++j) {
    const JointTransform& parent = world[parents[j]];
    world[j].rotation = parent.rotation * local_rotations[j];
    world[j].position = parent.position + parent.rotation * local_translations[j];
  }
}

Status ComputeWorldPose(const Skeleton& skeleton, const Clip& clip, int frame,
                        std::span<JointTransform> world) {
  MOTIONKB_RETURN_IF_ERROR(CheckShapes(skeleton, clip));
  if (frame < 0 || frame >= clip.frame_count()) {
    return Status::InvalidArgument("frame " + std::to_string(frame) + " is outside clip '" +
                                   clip.name + "' (" + std::to_string(clip.frame_count()) +
                                   " frames)");
  }
  if (world.size() != static_cast<size_t>(clip.joint_count)) {
    return Status::InvalidArgument("output holds " + std::to_string(world.size()) +
                                   " transforms for " + std::to_string(clip.joint_count) +
                                   " joints");
  }
  WorldPoseOfFrame(skeleton, clip, frame, world.data());
  return Status::Ok();
}

Status ComputeWorldPoses(const Skeleton& skeleton, const Clip& clip,
                         std::span<JointTransform> world) {
  MOTIONKB_RETURN_IF_ERROR(CheckShapes(skeleton, clip));
  const size_t needed = static_cast<size_t>(clip.frame_count()) * clip.joint_count;
  if (world.size() != needed) {
    return Status::InvalidArgument("output holds " + std::to_string(world.size()) +
                                   " transforms for " + std::to_string(needed) + " joint frames");
  }
  for (int f = 0; f < clip.frame_count(); ++f) {
    WorldPoseOfFrame(skeleton, clip, f, world.data() + static_cast<size_t>(f) * clip.joint_count);
  }
  return Status::Ok();
}

}  // namespace motionkb
