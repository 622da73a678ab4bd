#include "motion/motion_carrier.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace motionkb {
namespace {

// Joints from 0 down to the end of the carrier's search path, top first.
std::vector<int> SearchPath(const Skeleton& skeleton, int pelvis) {
  std::vector<int> path;
  const int joints = skeleton.joint_count();
  if (pelvis > 0 && pelvis < joints) {
    for (int j = pelvis; j >= 0; j = skeleton.joints[j].parent) path.push_back(j);
    std::reverse(path.begin(), path.end());
    return path;
  }
  if (joints == 0) return path;
  if (pelvis == 0) return {0};
  // No pelvis: down through joints with a single child joint (a static root above the body).
  for (int j = 0;;) {
    path.push_back(j);
    int child = -1, children = 0;
    for (int k = j + 1; k < joints; ++k) {
      if (skeleton.joints[k].parent == j) {
        child = k;
        ++children;
      }
    }
    if (children != 1) return path;
    j = child;
  }
}

bool SameRotation(const glm::quat& a, const glm::quat& b) {
  const float d = std::min(1.0f, std::abs(glm::dot(a, b)));
  return 2.0f * std::acos(d) <= kStaticRadians;
}

bool IsStatic(const Skeleton& skeleton, const Clip& clip, int joint) {
  const int joints = clip.joint_count;
  const glm::quat r0 = clip.rotations[joint];
  const glm::vec3 t0 = clip.LocalTranslation(skeleton, 0, joint);
  for (int f = 1; f < clip.frame_count(); ++f) {
    if (!SameRotation(clip.rotations[static_cast<size_t>(f) * joints + joint], r0)) return false;
    if (glm::length(clip.LocalTranslation(skeleton, f, joint) - t0) > kStaticMetres) return false;
  }
  return true;
}

// The path from joint 0 down to `carrier`, top first.
std::vector<int> PathTo(const Skeleton& skeleton, int carrier) {
  std::vector<int> path;
  for (int j = carrier; j >= 0; j = skeleton.joints[j].parent) path.push_back(j);
  std::reverse(path.begin(), path.end());
  return path;
}

// Composite transform of `path` at `frame`: joint 0's world transform times each local one.
JointTransform PathTransform(const Skeleton& skeleton, const Clip& clip, int frame,
                             const std::vector<int>& path) {
  JointTransform t;
  const size_t base = static_cast<size_t>(frame) * clip.joint_count;
  for (int j : path) {
    t.position += t.rotation * clip.LocalTranslation(skeleton, frame, j);
    t.rotation = t.rotation * clip.rotations[base + j];
  }
  t.rotation = glm::normalize(t.rotation);
  return t;
}

// Gives `clip` a translations array holding what the skeleton's offsets said.
void EnsureTranslations(const Skeleton& skeleton, Clip* clip) {
  if (clip->has_translations()) return;
  const int joints = clip->joint_count;
  clip->translations.resize(static_cast<size_t>(clip->frame_count()) * joints);
  for (int f = 0; f < clip->frame_count(); ++f) {
    for (int j = 1; j < joints; ++j) {
      clip->translations[static_cast<size_t>(f) * joints + j] = skeleton.joints[j].offset;
    }
  }
}

}  // namespace

int FindMotionCarrier(const Skeleton& skeleton, const Clip& clip, int pelvis) {
  if (clip.frame_count() == 0 || clip.joint_count != skeleton.joint_count()) return 0;
  const std::vector<int> path = SearchPath(skeleton, pelvis);
  if (path.empty()) return 0;
  for (int j : path) {
    if (!IsStatic(skeleton, clip, j)) return j;
  }
  return path.back();
}

int CommonMotionCarrier(const Skeleton& skeleton, std::span<const Clip* const> clips, int pelvis) {
  int carrier = -1;
  for (const Clip* clip : clips) {
    const int c = FindMotionCarrier(skeleton, *clip, pelvis);
    // Carriers lie on one path from joint 0, parents before children: the smallest index is
    // the highest joint.
    carrier = carrier < 0 ? c : std::min(carrier, c);
  }
  return std::max(carrier, 0);
}

JointTransform CarrierWorld(const Skeleton& skeleton, const Clip& clip, int frame, int carrier) {
  return PathTransform(skeleton, clip, frame, PathTo(skeleton, carrier));
}

Clip LiftCarrier(const Skeleton& skeleton, const Clip& clip, int carrier) {
  Clip out = clip;
  if (carrier <= 0 || carrier >= skeleton.joint_count()) return out;
  EnsureTranslations(skeleton, &out);
  const std::vector<int> path = PathTo(skeleton, carrier);
  const int joints = clip.joint_count;
  const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
  for (int f = 0; f < clip.frame_count(); ++f) {
    const JointTransform world = PathTransform(skeleton, clip, f, path);
    const size_t base = static_cast<size_t>(f) * joints;
    out.root_positions[f] = world.position;
    out.rotations[base] = world.rotation;
    for (size_t k = 1; k < path.size(); ++k) {
      out.rotations[base + path[k]] = identity;
      out.translations[base + path[k]] = glm::vec3(0.0f);
    }
  }
  return out;
}

Status LowerCarrier(const Skeleton& skeleton, const Clip& reference, int carrier, Clip* lifted,
                    const JointTransform& placement) {
  if (carrier <= 0) return Status::Ok();
  if (carrier >= skeleton.joint_count() || lifted->joint_count != skeleton.joint_count() ||
      reference.joint_count != skeleton.joint_count() || reference.frame_count() == 0) {
    return Status::InvalidArgument("clip '" + lifted->name +
                                   "' cannot be lowered onto its carrier: its shape or its "
                                   "reference clip's does not fit the skeleton");
  }
  EnsureTranslations(skeleton, lifted);
  const std::vector<int> path = PathTo(skeleton, carrier);
  const std::vector<int> above(path.begin(), path.end() - 1);
  // The static joints' world transform: the reference's, moved by the placement.
  const glm::vec3 root_position =
      placement.rotation * reference.root_positions[0] + placement.position;
  const glm::quat root_rotation = glm::normalize(placement.rotation * reference.rotations[0]);
  JointTransform parent = PathTransform(skeleton, reference, 0, above);
  parent.rotation = glm::normalize(placement.rotation * parent.rotation);
  parent.position = placement.rotation * parent.position + placement.position;
  const glm::quat inverse = glm::conjugate(parent.rotation);
  const int joints = lifted->joint_count;
  for (int f = 0; f < lifted->frame_count(); ++f) {
    const JointTransform world = PathTransform(skeleton, *lifted, f, path);
    const size_t base = static_cast<size_t>(f) * joints;
    lifted->root_positions[f] = root_position;
    for (int j : above) {
      lifted->rotations[base + j] = j == 0 ? root_rotation : reference.rotations[j];
      if (j > 0) lifted->translations[base + j] = reference.LocalTranslation(skeleton, 0, j);
    }
    glm::quat local = glm::normalize(inverse * world.rotation);
    if (f > 0 && glm::dot(local, lifted->rotations[base - joints + carrier]) < 0.0f) local = -local;
    lifted->rotations[base + carrier] = local;
    lifted->translations[base + carrier] = inverse * (world.position - parent.position);
  }
  return Status::Ok();
}

}  // namespace motionkb
