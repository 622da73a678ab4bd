#pragma once
// The JSON views the service still writes itself (a clip, a skeleton, facts, analysis, poses),
// kept verbatim in this one file while app/json_views takes them over for both shells.

#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <vector>

#include "db/library.h"
#include "motion/clip_analysis.h"
#include "motion/forward_kinematics.h"
#include "motion/skeleton.h"
#include "query/pose.h"

namespace motionkb {

nlohmann::json ClipJson(const ClipInfo& info, int64_t revision);
nlohmann::json SkeletonJson(const Skeleton& skeleton, int64_t clip_count);
nlohmann::json FactValue(float value, bool angle = false);
// Facts with angles in degrees (*_deg), unmeasured ones null.
nlohmann::json FactsJson(const MotionFacts& f);
nlohmann::json AnalysisJson(const ClipAnalysis& a);

// Buffers for one pose of `joints` joints.
struct PoseBuffers {
  explicit PoseBuffers(size_t joints) : rotations(joints), translations(joints), world(joints) {}
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<JointTransform> world;
  PoseSpan Span() { return {&root, rotations, translations}; }
};

// A pose as JSON: root_position, rotations [J][4] ([x, y, z, w]) and, with `world`, each
// joint's world position [J][3] (translations[0] must hold the root position).
nlohmann::json PoseJson(const Skeleton& skeleton, PoseBuffers& pose, bool world);
nlohmann::json JointNamesJson(const Skeleton& skeleton);

}  // namespace motionkb
