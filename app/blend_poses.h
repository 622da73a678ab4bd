#pragma once
// POST /v1/blend operation poses: stored clips sampled at their times and blended by weight
// (query/pose.h BlendPoses), and its JSON. The service parses its fields and spells them in
// messages (app/setting_spelling.h); the command line has no pose blend yet.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/sample_clip.h"
#include "app/setting_spelling.h"
#include "app/stored_clip.h"
#include "db/library.h"
#include "query/pose.h"

namespace motionkb {

// One source of the blend: a stored clip (a name or "#id"), the time sampled, its weight.
struct PoseSource {
  std::string clip;
  double time = 0.0;    // s from the clip's first frame, finite
  double weight = 1.0;  // >= 0, finite; the weights are normalised
};

struct PoseBlendRequest {
  std::vector<PoseSource> sources;  // at least one
  TimeWrap wrap = TimeWrap::kClamp;
  bool world = false;  // also each joint's world position

  // kInvalidArgument naming the setting as `spell` does, `bad` (optional) getting its name:
  // sources (none), sources[i].time or sources[i].weight.
  Status Validate(const SettingSpelling& spell, std::string* bad = nullptr) const;
};

// The blend: each distinct clip once (another performer of the first clip's rig carried onto
// the first clip's skeleton, whose offsets win), per source its clip, time and normalised
// weight, and the blended pose on the first clip's skeleton.
struct PoseBlendOutcome {
  std::vector<StoredClip> clips;  // one per distinct clip name, in the order first named
  std::vector<size_t> clip_of;    // per source: its clip in `clips`
  std::vector<double> times;      // per source
  std::vector<double> weights;    // per source, normalised to sum 1
  PoseBuffers pose;               // world computed when asked
};

// The request validated, the clips loaded from `library` and sampled, then blended. Besides
// Validate's errors (with `spell` and `bad`): kNotFound naming sources[i].clip when a clip does
// not exist, kInvalidArgument naming sources[i].clip when its skeleton has other joints than
// the first clip's, or sources when the weights sum to 0.
Result<PoseBlendOutcome> BlendStoredPoses(Library& library, const PoseBlendRequest& request,
                                          const SettingSpelling& spell, std::string* bad = nullptr);

// operation ("poses"), joints (names), sources [{clip_id, clip, time, weight (normalised)}],
// pose (PoseJson, app/sample_clip.h).
nlohmann::json PoseBlendJson(const PoseBlendOutcome& outcome);

}  // namespace motionkb
