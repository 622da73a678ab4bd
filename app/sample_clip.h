#pragma once
// `motionkb sample`: the pose of a stored clip at a time (query/pose.h SamplePose): local
// rotations, Euler angles, world positions, and its JSON.

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/setting_spelling.h"
#include "app/stored_clip.h"
#include "db/library.h"
#include "motion/euler.h"
#include "motion/forward_kinematics.h"
#include "query/pose.h"

namespace motionkb {

// One pose of a skeleton in buffers it owns: the root position, each joint's local rotation
// and translation (translations[0] holds the root position) and, once ComputeWorld has run,
// each joint's world transform.
struct PoseBuffers {
  explicit PoseBuffers(size_t joints = 0) : rotations(joints), translations(joints) {}
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<JointTransform> world;  // empty until ComputeWorld
  PoseSpan Span() { return {&root, rotations, translations}; }
  PoseView View() const { return {root, rotations, translations}; }
};

// pose.world from its local rotations and translations down `skeleton`'s hierarchy.
void ComputeWorld(const Skeleton& skeleton, PoseBuffers& pose);

// A pose as JSON: root_position, rotations [J][4] ([x, y, z, w]) and, when its world is
// computed, each joint's world_positions [J][3].
nlohmann::json PoseJson(const PoseBuffers& pose);

struct SampleRequest {
  std::string clip;   // a name or "#id"
  double time = 0.0;  // s from the clip's first frame, finite
  TimeWrap wrap = TimeWrap::kClamp;
  std::string euler_order = "ZXY";  // of the Euler angles reported

  // The Euler order, or kInvalidArgument naming `time` or `euler_order` as `spell` does.
  Result<EulerOrder> Validate(const SettingSpelling& spell) const;
};

// The pose, its world transforms computed, in the skeleton's joint order.
struct SampleOutcome {
  StoredClip stored;
  double time = 0.0;
  TimeWrap wrap = TimeWrap::kClamp;
  EulerOrder order = EulerOrder::kZXY;
  PoseBuffers pose;
};

// The request validated, the clip loaded (kNotFound) and sampled.
Result<SampleOutcome> SampleStoredClip(Library& library, const SampleRequest& request,
                                       const SettingSpelling& spell);

// clip, time, wrap (clamp or loop), fps, frame_count, frame (time x fps), root_position,
// euler_order, joints [{name, rotation [x, y, z, w], euler_deg, world_position}].
nlohmann::json SampleJson(const SampleOutcome& outcome);

// POST /v1/sample: a stored clip's poses at several times.
struct SampleTimesRequest {
  std::vector<double> times;  // s from the clip's first frame, at least one, each finite
  TimeWrap wrap = TimeWrap::kClamp;
  bool world = false;  // also each joint's world position

  // kInvalidArgument naming `times` (or "times[i]") as `spell` does.
  Status Validate(const SettingSpelling& spell) const;
};

struct SampledTimes {
  StoredClip stored;
  std::vector<double> times;
  std::vector<PoseBuffers> poses;  // one per time; world computed when asked
};

// The request validated and the clip the caller loaded sampled at each time.
Result<SampledTimes> SampleTimes(StoredClip stored, const SampleTimesRequest& request,
                                 const SettingSpelling& spell);

// clip_id, clip, duration_seconds, joints (names), poses [PoseJson plus time].
nlohmann::json SampledTimesJson(const SampledTimes& sampled);

}  // namespace motionkb
