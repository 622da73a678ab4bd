#include "exporters/body_mesh.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <string>

namespace motionkb {

Status BodyMesh::Validate(int joint_count) const {
  const size_t n = positions.size();
  if (n == 0) return Status::InvalidArgument("body mesh has no vertices");
  if (indices.empty() || indices.size() % 3 != 0) {
    return Status::InvalidArgument("body mesh has " + std::to_string(indices.size()) +
                                   " indices; triangles need a positive multiple of three");
  }
  if (normals.size() != n || joints.size() != n || weights.size() != n) {
    return Status::InvalidArgument("body mesh has " + std::to_string(n) + " positions but " +
                                   std::to_string(normals.size()) + " normals, " +
                                   std::to_string(joints.size()) + " joint sets and " +
                                   std::to_string(weights.size()) + " weight sets");
  }
  for (uint32_t index : indices) {
    if (index >= n) {
      return Status::InvalidArgument("body mesh index " + std::to_string(index) + " is past its " +
                                     std::to_string(n) + " vertices");
    }
  }
  for (size_t v = 0; v < n; ++v) {
    const std::string where = "body mesh vertex " + std::to_string(v);
    const glm::vec3& p = positions[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return Status::InvalidArgument(where + " has a non-finite position");
    }
    const float length = glm::length(normals[v]);
    if (!(std::abs(length - 1.0f) < 1e-4f)) {
      return Status::InvalidArgument(where + " has a normal of length " + std::to_string(length));
    }
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const float w = weights[v][k];
      if (!(w >= 0.0f && w <= 1.0f)) {
        return Status::InvalidArgument(where + " has weight " + std::to_string(w));
      }
      sum += w;
      if (joints[v][k] >= joint_count) {
        return Status::InvalidArgument(where + " is bound to joint " +
                                       std::to_string(joints[v][k]) + " of " +
                                       std::to_string(joint_count));
      }
      for (int m = 0; m < k; ++m) {
        if (w > 0.0f && weights[v][m] > 0.0f && joints[v][m] == joints[v][k]) {
          return Status::InvalidArgument(where + " lists joint " + std::to_string(joints[v][k]) +
                                         " twice");
        }
      }
    }
    if (!(std::abs(sum - 1.0f) < 1e-5f)) {
      return Status::InvalidArgument(where + " has weights summing to " + std::to_string(sum));
    }
  }
  return Status::Ok();
}

std::vector<glm::vec3> RestPositions(const Skeleton& skeleton) {
  std::vector<glm::vec3> world(skeleton.joints.size());
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    world[j] = joint.parent < 0 ? joint.offset : world[joint.parent] + joint.offset;
  }
  return world;
}

}  // namespace motionkb
