#pragma once
// The joint-limits policy of POST and PUT /v1/clips (?limits=report|clamp|reject), as
// `motionkb import --limits` applies it to each file.

#include <nlohmann/json.hpp>

#include "api/service/problem.h"
#include "api/service/request_bodies.h"
#include "app/library_import.h"
#include "motion/joint_limits.h"
#include "motion/skeleton.h"

namespace motionkb {

// The 422 for a clip that ?limits=reject refuses: the detail (ApplyLimitPolicy's) names the
// joint, frame, axis and angle; so do the members joint, frame, axis and angle_deg.
Problem LimitProblem(const Status& status, const Skeleton& skeleton, const LimitReport& report);

// Applies `policy` to a POST or PUT /v1/clips motion against `stored` (the stored record of
// its skeleton: limits set there rule), as ImportMotionFiles does to each file's clips
// (app/library_import.cpp ApplyLimits): ApplyLimitPolicy on the frames (baked from the keys
// for a keyframe clip); clamp rewrites the frames, or clamps the keys (ClampKeysToLimits) so
// that the stored keys re-bake to the clamped frames. `out` gets the answer's "limits" member.
Problem ApplyClipLimits(LimitPolicy policy, const Skeleton& stored, ParsedMotion& motion,
                        nlohmann::json& out);

}  // namespace motionkb
