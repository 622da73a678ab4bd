#pragma once
// An authored clip: sparse keys per joint (time, local rotation) and for the root (time,
// position), kept as keys so an author can reopen and edit them. Dense frames are derived at
// the clip's fps through interpolating cubic B-splines (motion/bspline.h, docs/authoring.md).
// This is the editable form; Clip (motion/clip.h) is the dense runtime form.

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct RotationKey {
  double time = 0.0;                           // seconds from the clip's start
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // local to the parent, unit length
};

struct PositionKey {
  double time = 0.0;         // seconds from the clip's start
  glm::vec3 position{0.0f};  // the root's world translation, metres
};

struct KeyframeClip {
  std::string name;
  std::string group;        // group path, "" for the top level
  int64_t skeleton_id = 0;  // the stored skeleton the keys animate; 0 until resolved
  double fps = 30.0;        // rate of the derived dense frames
  double duration = 0.0;    // seconds, > 0; frames cover [0, duration] inclusive
  // A cycle: the curves are periodic with period `duration` (the state at `duration` equals
  // the state at 0, except that the root may advance by a constant offset per cycle).
  bool loop = false;
  // Baking clamps into the skeleton's joint limits every frame whose rotation leaves them
  // (ApplyLimitPolicy's clamp, motion/joint_limits.h), after the splines: set by ClampKeysToLimits
  // (imports with `--limits clamp`) and stored with the keys, so a re-bake of the stored keys
  // gives the stored frames again. Keys and splines are not changed by it.
  bool clamp_to_limits = false;
  std::vector<PositionKey> root_keys;  // ascending times in [0, duration]; empty: the root
                                       // stays at the skeleton's rest offset
  // [joint]: ascending times in [0, duration]; an empty track holds the rest pose (identity).
  // Size equals the skeleton's joint count.
  std::vector<std::vector<RotationKey>> rotation_keys;
  std::map<std::string, std::string> tags;
  std::string description;
  std::string source_file;   // provenance, copied into the baked clip (motion/clip.h)
  std::string content_hash;  // of the authored document, so an unchanged re-import is skipped

  // Frames the dense clip has: round(duration * fps) + 1.
  int frame_count() const;
  // Sizes agree with the skeleton, times finite, ascending and inside [0, duration], keys unit
  // quaternions, fps and duration positive. kInvalidArgument naming the joint and key.
  Status Validate(const Skeleton& skeleton) const;
};

// The dense clip the keys describe: frame f at time f / fps, rotations and root positions from
// the B-splines through the keys (clamped into the skeleton's joint limits when
// keys.clamp_to_limits). Name, group, tags, description, provenance and skeleton_id are copied.
Result<Clip> BakeKeyframeClip(const KeyframeClip& keys, const Skeleton& skeleton);

// Clamps every rotation key that leaves its joint's limits into them (as ApplyLimitPolicy
// clamps a frame: the out-of-range Euler angles clamped, the key's hemisphere kept; keys inside
// their limits are left bit for bit) and sets keys.clamp_to_limits, so that baking also clamps
// what the curves between keys still overshoot. Returns how many keys changed. Track sizes
// must match the skeleton (Validate).
int ClampKeysToLimits(const Skeleton& skeleton, KeyframeClip& keys);

}  // namespace motionkb
