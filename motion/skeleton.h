#pragma once
// A skeleton: named joints in a tree, parents before children, joint 0 the root.

#include <cstdint>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "motion/euler.h"

namespace motionkb {

// Per-axis angle ranges a joint may move within, as Euler angles of its local rotation in
// `order` (radians). min[i] <= max[i] for the i-th listed axis.
struct JointLimits {
  EulerOrder order = EulerOrder::kZXY;
  glm::vec3 min{0.0f};
  glm::vec3 max{0.0f};
};

struct Joint {
  std::string name;                   // unique within the skeleton
  int parent = -1;                    // index of the parent joint; -1 only for joint 0
  glm::vec3 offset{0.0f};             // rest translation from the parent, metres
  std::optional<JointLimits> limits;  // none: the joint moves freely
};

// A BVH "End Site": a leaf point below a joint with no channels of its own.
struct EndSite {
  int parent = -1;         // joint index
  glm::vec3 offset{0.0f};  // metres
};

struct Skeleton {
  int64_t id = 0;             // library record id; 0 until stored
  std::string name;           // a label for people, e.g. the first file it came from
  std::vector<Joint> joints;  // joint 0 is the root
  std::vector<EndSite> end_sites;
  // Source units per metre were scaled by this factor on import (0.01 for centimetres).
  float unit_scale = 1.0f;

  int joint_count() const { return static_cast<int>(joints.size()); }
  // Index of the joint named `name`, or -1.
  int FindJoint(std::string_view name) const;
  // Parents before children, unique non-empty names, one root, end sites on real joints.
  Status Validate() const;
  // Same joint names and parents, offsets and end sites within `tolerance` metres: such
  // skeletons share one library record.
  bool SameStructure(const Skeleton& other, float tolerance) const;
  // Same joint names and parents, in the same order: the rule for every job that combines
  // clips of two skeleton records (transition, blend, synthesis). Offsets may differ (two
  // performers of one rig); such a clip is carried onto the other record with
  // CarryClipOnto (motion/retarget.h) before its frames are mixed.
  bool SameJoints(const Skeleton& other) const;
};

}  // namespace motionkb
