#pragma once
// Helpers for the glTF, mesh and CSV tests: synthetic skeletons and clips, world positions,
// a small builder for hand-made glTF files, and running the node scripts under tests/js.

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/imported_motion.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb::testing {

// Five joints (Hips, Spine, Head, LeftLeg, RightLeg) in metres with end sites, `frames` frames
// at `fps`, rotations on sines and a root walking along +Z. `translations` also animates the
// non-root joints' translations; the clip has a group, tags and a description.
ImportedMotion SyntheticClip(const std::string& name, int frames, double fps = 30.0,
                             bool translations = false);

// World positions [frame * joints + joint] by our forward kinematics.
std::vector<glm::vec3> WorldPositions(const Skeleton& skeleton, const Clip& clip);

// The largest distance in millimetres between same-named joints of two clips at every frame.
// Fails the test (and returns infinity) when frame counts differ or a joint is missing.
double MaxWorldDistanceMm(const Skeleton& a_skeleton, const Clip& a, const Skeleton& b_skeleton,
                          const Clip& b);

// A hand-made glTF: JSON plus one binary buffer that accessors are appended to.
class GltfBuilder {
 public:
  GltfBuilder();
  nlohmann::json& json() { return json_; }
  // Appends float values as an accessor of `type` ("SCALAR", "VEC3", ...); returns its index.
  int AddFloats(const std::vector<float>& values, const std::string& type,
                bool with_min_max = false);
  int AddNode(const std::string& name, std::vector<double> translation = {},
              std::vector<int> children = {});
  // A sampler and channel on a new or the last animation (`new_animation`).
  void AddChannel(int node, const std::string& path, const std::vector<float>& times,
                  const std::vector<float>& values, const std::string& interpolation = "LINEAR",
                  const std::string& animation_name = "anim", bool new_animation = false);
  std::string Gltf() const;  // .gltf text, the buffer as a data: URI
  std::string Glb() const;   // .glb bytes
  const std::vector<uint8_t>& buffer() const { return buffer_; }

 private:
  nlohmann::json Finished(bool embed) const;
  nlohmann::json json_;
  std::vector<uint8_t> buffer_;
};

}  // namespace motionkb::testing
