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

struct SampleRequest {
  std::string clip;   // a name or "#id"
  double time = 0.0;  // s from the clip's first frame, finite
  TimeWrap wrap = TimeWrap::kClamp;
  std::string euler_order = "ZXY";  // of the Euler angles reported

  // The Euler order, or kInvalidArgument naming `time` or `euler_order` as `spell` does.
  Result<EulerOrder> Validate(const SettingSpelling& spell) const;
};

// The pose: the root position, each joint's local rotation and translation and its world
// transform, in the skeleton's joint order.
struct SampleOutcome {
  StoredClip stored;
  double time = 0.0;
  TimeWrap wrap = TimeWrap::kClamp;
  EulerOrder order = EulerOrder::kZXY;
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  std::vector<JointTransform> world;
};

// The request validated, the clip loaded (kNotFound) and sampled.
Result<SampleOutcome> SampleStoredClip(Library& library, const SampleRequest& request,
                                       const SettingSpelling& spell);

// clip, time, wrap (clamp or loop), fps, frame_count, frame (time x fps), root_position,
// euler_order, joints [{name, rotation [x, y, z, w], euler_deg, world_position}].
nlohmann::json SampleJson(const SampleOutcome& outcome);

}  // namespace motionkb
