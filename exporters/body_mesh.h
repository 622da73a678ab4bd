#pragma once
// A visible body for an exported skeleton: triangles in the skeleton's rest pose, each vertex
// bound to at most four joints. Built by exporters/mannequin.h or exporters/mesh_skinning.h and
// written by exporters/gltf_writer.h as a skinned glTF mesh.

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <vector>

#include "base/status.h"
#include "motion/skeleton.h"

namespace motionkb {

struct BodyMesh {
  std::vector<glm::vec3> positions;  // metres, in the rest pose (every joint rotation identity)
  std::vector<glm::vec3> normals;    // unit length, one per position
  std::vector<std::array<uint16_t, 4>> joints;  // [vertex]: joint indices; unused slots 0
  std::vector<glm::vec4> weights;               // [vertex]: matching weights, >= 0, summing to 1
  std::vector<uint32_t> indices;  // three per triangle, counter-clockwise from outside

  size_t vertex_count() const { return positions.size(); }
  // Array sizes agree, indices and joints are in range, normals are unit, weights sum to 1
  // and a joint appears at most once among a vertex's non-zero weights.
  Status Validate(int joint_count) const;
};

// World positions of the joints in the rest pose: offsets accumulated, rotations identity.
std::vector<glm::vec3> RestPositions(const Skeleton& skeleton);

}  // namespace motionkb
