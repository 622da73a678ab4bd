#include "motion/clip.h"

#include <cmath>

namespace motionkb {
namespace {

bool Finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

glm::vec3 Clip::LocalTranslation(const Skeleton& skeleton, int frame, int joint) const {
  if (joint == 0) return root_positions[frame];
  if (has_translations()) {
    return translations[static_cast<size_t>(frame) * joint_count + joint];
  }
  return skeleton.joints[joint].offset;
}

Status Clip::Validate(const Skeleton& skeleton) const {
  if (joint_count != skeleton.joint_count()) {
    return Status::InvalidArgument("clip '" + name + "' has " + std::to_string(joint_count) +
                                   " joints but its skeleton has " +
                                   std::to_string(skeleton.joint_count()));
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    return Status::InvalidArgument("clip '" + name + "' has a frame rate that is not positive");
  }
  const size_t frames = root_positions.size();
  if (frames == 0) return Status::InvalidArgument("clip '" + name + "' has no frames");
  if (rotations.size() != frames * joint_count) {
    return Status::InvalidArgument("clip '" + name + "' has " + std::to_string(rotations.size()) +
                                   " rotations for " + std::to_string(frames) + " frames of " +
                                   std::to_string(joint_count) + " joints");
  }
  if (!translations.empty() && translations.size() != frames * joint_count) {
    return Status::InvalidArgument(
        "clip '" + name + "' has " + std::to_string(translations.size()) + " translations for " +
        std::to_string(frames) + " frames of " + std::to_string(joint_count) + " joints");
  }
  for (size_t f = 0; f < frames; ++f) {
    if (!Finite(root_positions[f])) {
      return Status::InvalidArgument("clip '" + name + "' frame " + std::to_string(f) +
                                     ": root position is not finite");
    }
    for (int j = 0; j < joint_count; ++j) {
      const glm::quat& q = rotations[f * joint_count + j];
      const float norm2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
      if (!std::isfinite(norm2) || std::abs(norm2 - 1.0f) > 1e-3f) {
        return Status::InvalidArgument("clip '" + name + "' frame " + std::to_string(f) +
                                       ", joint '" + skeleton.joints[j].name +
                                       "': rotation is not a unit quaternion");
      }
      if (!translations.empty() && !Finite(translations[f * joint_count + j])) {
        return Status::InvalidArgument("clip '" + name + "' frame " + std::to_string(f) +
                                       ", joint '" + skeleton.joints[j].name +
                                       "': translation is not finite");
      }
    }
  }
  return Status::Ok();
}

}  // namespace motionkb
