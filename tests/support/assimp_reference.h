#pragma once
// TEST-ONLY reference: reads a BVH file with Assimp's BVH importer, an implementation independent
// of motionkb's own importer, so tests can cross-check joint world positions against it. Nothing
// outside tests/ may depend on this or on Assimp.
//
// What Assimp 5.2 does with a BVH file (checked against the installed library):
//  - The scene root node IS the file's ROOT joint; there is no synthetic root node.
//  - An End Site becomes a child node named "EndSite_<parent joint name>" with no animation track.
//  - Each joint gets one aiNodeAnim track. Rotation keys: one per frame, key time = frame index
//    (ticks are frames; mTicksPerSecond = 1 / Frame Time), built as the product of the per-axis
//    rotations in listed channel order, in float. Position keys: one per frame, taken from the
//    position channels (they REPLACE the OFFSET), but only for joints with exactly 6 channels;
//    any other joint gets a single key holding its OFFSET, so position channels on a joint with
//    3 (or 4, 5...) channels are silently ignored.

#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace motionkb::testing {

// World positions of every BVH joint as Assimp's BVH importer sees them, in the file's own units.
struct AssimpWorldPositions {
  std::vector<std::string> joint_names;  // real joints, file (depth-first) order, no End Sites
  std::vector<int> frames;               // the frames evaluated
  std::vector<glm::vec3> positions;      // [i * joint_names.size() + joint], frame frames[i]
};

// Reads `path` with Assimp (no post-processing that changes the hierarchy or units) and evaluates
// the animation at every `frame_step`-th frame. Returns false and sets *error on failure.
bool ReadAssimpWorldPositions(const std::string& path, int frame_step, AssimpWorldPositions* out,
                              std::string* error);

}  // namespace motionkb::testing
