#include "motion/skeleton.h"

#include <cmath>
#include <unordered_set>

#include "base/utf8.h"

namespace motionkb {
namespace {

bool Near(const glm::vec3& a, const glm::vec3& b, float tolerance) {
  return std::abs(a.x - b.x) <= tolerance && std::abs(a.y - b.y) <= tolerance &&
         std::abs(a.z - b.z) <= tolerance;
}

}  // namespace

int Skeleton::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Status Skeleton::Validate() const {
  if (joints.empty()) return Status::InvalidArgument("skeleton has no joints");
  MOTIONKB_RETURN_IF_ERROR(CheckUtf8(name, "skeleton name"));
  std::unordered_set<std::string_view> names;
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& joint = joints[i];
    if (joint.name.empty()) {
      return Status::InvalidArgument("joint " + std::to_string(i) + " has an empty name");
    }
    MOTIONKB_RETURN_IF_ERROR(CheckUtf8(joint.name, "joint " + std::to_string(i) + " name"));
    for (char c : joint.name) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        return Status::InvalidArgument("joint " + std::to_string(i) + " name '" +
                                       QuoteForMessage(joint.name) + "' has a control character");
      }
    }
    if (!names.insert(joint.name).second) {
      return Status::InvalidArgument("duplicate joint name '" + joint.name + "'");
    }
    if (i == 0 ? joint.parent != -1 : (joint.parent < 0 || joint.parent >= static_cast<int>(i))) {
      return Status::InvalidArgument("joint '" + joint.name + "' has parent " +
                                     std::to_string(joint.parent) +
                                     "; parents must come before children and only joint 0 is "
                                     "the root");
    }
    if (!std::isfinite(joint.offset.x) || !std::isfinite(joint.offset.y) ||
        !std::isfinite(joint.offset.z)) {
      return Status::InvalidArgument("joint '" + joint.name + "' has a non-finite offset");
    }
    if (joint.limits) {
      for (int a = 0; a < 3; ++a) {
        if (!(joint.limits->min[a] <= joint.limits->max[a])) {
          return Status::InvalidArgument("joint '" + joint.name + "' has limit min > max on axis " +
                                         std::to_string(a));
        }
      }
    }
  }
  for (const EndSite& site : end_sites) {
    if (site.parent < 0 || site.parent >= joint_count()) {
      return Status::InvalidArgument("end site refers to joint " + std::to_string(site.parent) +
                                     " which does not exist");
    }
  }
  if (!(unit_scale > 0.0f) || !std::isfinite(unit_scale)) {
    return Status::InvalidArgument("unit scale must be positive");
  }
  return Status::Ok();
}

bool Skeleton::SameJoints(const Skeleton& other) const {
  if (joints.size() != other.joints.size()) return false;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name != other.joints[i].name || joints[i].parent != other.joints[i].parent) {
      return false;
    }
  }
  return true;
}

bool Skeleton::SameStructure(const Skeleton& other, float tolerance) const {
  if (!SameJoints(other) || end_sites.size() != other.end_sites.size()) return false;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (!Near(joints[i].offset, other.joints[i].offset, tolerance)) return false;
  }
  for (size_t i = 0; i < end_sites.size(); ++i) {
    if (end_sites[i].parent != other.end_sites[i].parent ||
        !Near(end_sites[i].offset, other.end_sites[i].offset, tolerance)) {
      return false;
    }
  }
  return true;
}

}  // namespace motionkb
