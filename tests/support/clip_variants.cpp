#include "tests/support/clip_variants.h"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>
#include <vector>

#include "motion/forward_kinematics.h"

namespace motionkb::testing {

ClipVariant RotatedAboutVertical(const Skeleton& skeleton, const Clip& clip, double radians,
                                 glm::vec3 translation) {
  ClipVariant out{skeleton, clip};
  // Joint 0's world transform is its local one, so turning the world turns joint 0 alone.
  const glm::quat turn = glm::angleAxis(static_cast<float>(radians), glm::vec3(0, 1, 0));
  const int joints = clip.joint_count;
  for (int f = 0; f < clip.frame_count(); ++f) {
    out.clip.root_positions[f] = turn * clip.root_positions[f] + translation;
    glm::quat& root = out.clip.rotations[static_cast<size_t>(f) * joints];
    root = glm::normalize(turn * root);
  }
  return out;
}

ClipVariant RotatedAtCarrier(const Skeleton& skeleton, const Clip& clip, double radians,
                             glm::vec3 translation, int carrier) {
  if (carrier == 0) return RotatedAboutVertical(skeleton, clip, radians, translation);
  ClipVariant out{skeleton, clip};
  const int joints = clip.joint_count;
  const int frames = clip.frame_count();
  if (!clip.has_translations()) {
    out.clip.translations.resize(static_cast<size_t>(frames) * joints);
    for (int f = 0; f < frames; ++f) {
      for (int j = 0; j < joints; ++j) {
        out.clip.translations[static_cast<size_t>(f) * joints + j] =
            clip.LocalTranslation(skeleton, f, j);
      }
    }
  }
  const glm::quat turn = glm::angleAxis(static_cast<float>(radians), glm::vec3(0, 1, 0));
  const int parent = skeleton.joints[carrier].parent;
  std::vector<JointTransform> world(joints);
  for (int f = 0; f < frames; ++f) {
    EXPECT_TRUE(ComputeWorldPose(skeleton, clip, f, world).ok());
    const JointTransform& above = world[parent];
    const JointTransform& mine = world[carrier];
    // New world transform of the carrier: turned and moved; expressed under the same parent.
    const glm::quat inverse = glm::inverse(above.rotation);
    const size_t k = static_cast<size_t>(f) * joints + carrier;
    out.clip.rotations[k] = glm::normalize(inverse * turn * mine.rotation);
    out.clip.translations[k] = inverse * (turn * mine.position + translation - above.position);
  }
  return out;
}

ClipVariant WithStaticRoot(const Skeleton& skeleton, const Clip& clip,
                           const std::string& root_name) {
  ClipVariant out;
  out.skeleton = skeleton;
  out.skeleton.id = 0;
  Joint root;
  root.name = root_name;
  out.skeleton.joints.insert(out.skeleton.joints.begin(), root);
  for (size_t j = 1; j < out.skeleton.joints.size(); ++j) out.skeleton.joints[j].parent += 1;
  out.skeleton.joints[1].offset = glm::vec3(0.0f);
  for (EndSite& site : out.skeleton.end_sites) site.parent += 1;

  out.clip = clip;
  out.clip.id = 0;
  out.clip.skeleton_id = 0;
  const int old_joints = clip.joint_count;
  const int joints = old_joints + 1;
  out.clip.joint_count = joints;
  const int frames = clip.frame_count();
  out.clip.rotations.assign(static_cast<size_t>(frames) * joints, glm::quat(1, 0, 0, 0));
  out.clip.translations.assign(static_cast<size_t>(frames) * joints, glm::vec3(0.0f));
  for (int f = 0; f < frames; ++f) {
    const size_t from = static_cast<size_t>(f) * old_joints;
    const size_t to = static_cast<size_t>(f) * joints;
    for (int j = 0; j < old_joints; ++j) {
      out.clip.rotations[to + j + 1] = clip.rotations[from + j];
      out.clip.translations[to + j + 1] = clip.LocalTranslation(skeleton, f, j);
    }
    out.clip.root_positions[f] = glm::vec3(0.0f);
  }
  return out;
}

ClipVariant Scaled(const Skeleton& skeleton, const Clip& clip, double factor) {
  const auto k = static_cast<float>(factor);
  ClipVariant out{skeleton, clip};
  out.skeleton.id = 0;
  out.clip.id = 0;
  out.clip.skeleton_id = 0;
  for (Joint& joint : out.skeleton.joints) joint.offset *= k;
  for (EndSite& site : out.skeleton.end_sites) site.offset *= k;
  for (glm::vec3& p : out.clip.root_positions) p *= k;
  for (glm::vec3& t : out.clip.translations) t *= k;
  return out;
}

ClipVariant RenamedJoints(const Skeleton& skeleton, const Clip& clip,
                          const std::function<std::string(const std::string&)>& rename) {
  ClipVariant out{skeleton, clip};
  out.skeleton.id = 0;
  out.clip.skeleton_id = 0;
  for (Joint& joint : out.skeleton.joints) joint.name = rename(joint.name);
  return out;
}

}  // namespace motionkb::testing
