#pragma once
// What only the service writes on top of app/'s views (app/clip_views.h): a clip's ETag and
// links, and a sampled pose.

#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <vector>

#include "db/library.h"
#include "motion/forward_kinematics.h"
#include "motion/skeleton.h"
#include "query/pose.h"

namespace motionkb {

// Adds `etag` and `links` (self, frames, revisions, export, skeleton) to a view of the clip
// `info` at `revision` (app/clip_views.h ClipJson or ClipDetailJson).
void AddClipResourceFields(const ClipInfo& info, int64_t revision, nlohmann::json& view);

// app/clip_views.h ClipJson with the service's etag and links.
nlohmann::json ClipResourceJson(const ClipInfo& info, int64_t revision);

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

}  // namespace motionkb
