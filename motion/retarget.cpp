#include "motion/retarget.h"

#include <glm/geometric.hpp>
#include <string>

#include "motion/feet.h"
#include "motion/skeleton_measures.h"

namespace motionkb {
namespace {

// `t` with its component along the unit `up` scaled by `ratio` and the rest moved `ratio`
// times as far from `anchor`'s.
glm::vec3 ScaleAbout(const glm::vec3& t, const glm::vec3& anchor, const glm::vec3& up,
                     float ratio) {
  const glm::vec3 height = glm::dot(t, up) * up;
  const glm::vec3 floor = t - height;
  const glm::vec3 anchor_floor = anchor - glm::dot(anchor, up) * up;
  return ratio * height + anchor_floor + ratio * (floor - anchor_floor);
}

}  // namespace

Result<Clip> CarryClipOnto(const Clip& clip, const Skeleton& from, const Skeleton& to) {
  if (!from.SameJoints(to)) {
    return Status::InvalidArgument(
        "skeletons '" + from.name + "' (#" + std::to_string(from.id) + ") and '" + to.name +
        "' (#" + std::to_string(to.id) +
        ") have other joints (names or parents differ); clips of one cannot play on the other");
  }
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(from));
  Clip out = clip;
  out.skeleton_id = to.id;
  const int frames = clip.frame_count();
  if (frames == 0) return out;
  const int joints = from.joint_count();
  const float ratio = static_cast<float>(LegLengthRatio(from, to));
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  const glm::vec3 root_anchor = clip.root_positions[0];
  for (glm::vec3& p : out.root_positions) p = ScaleAbout(p, root_anchor, up, ratio);
  if (!clip.has_translations()) return out;
  const SkeletonFeet feet = DetectFeet(from);
  const int motion_root = feet.pelvis > 0 ? feet.pelvis : -1;
  // The motion root's local frame: its parent's at the first frame (a static root's).
  glm::vec3 local_up = up;
  if (motion_root > 0) {
    glm::quat parent_rotation(1.0f, 0.0f, 0.0f, 0.0f);
    for (int j = from.joints[motion_root].parent; j >= 0; j = from.joints[j].parent) {
      parent_rotation = clip.rotations[j] * parent_rotation;
    }
    local_up = glm::normalize(glm::conjugate(parent_rotation) * up);
  }
  for (int j = 1; j < joints; ++j) {
    // A bone keeps the direction the clip gives it and takes the target's length; a joint of
    // no rest length in the source moves by the offsets' difference.
    const float from_length = glm::length(from.joints[j].offset);
    const float bone = from_length > 1e-6f ? glm::length(to.joints[j].offset) / from_length : 1.0f;
    const glm::vec3 shift =
        from_length > 1e-6f ? glm::vec3(0.0f) : to.joints[j].offset - from.joints[j].offset;
    const glm::vec3 anchor = clip.translations[j];
    for (int f = 0; f < frames; ++f) {
      glm::vec3& t = out.translations[static_cast<size_t>(f) * joints + j];
      t = j == motion_root ? ScaleAbout(t, anchor, local_up, ratio) : bone * t + shift;
    }
  }
  return out;
}

}  // namespace motionkb
