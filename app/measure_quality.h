#pragma once
// `motionkb quality`, and the quality part of every made clip's answer (transition, retime):
// foot skate, continuity and joint limits of a clip (query/motion_quality.h), and its JSON.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/stored_clip.h"
#include "db/library.h"
#include "query/motion_quality.h"

namespace motionkb {

// Foot skate (null without feet), note, continuity and joint limits, angles in degrees:
// skate {contacts, mean_cm, max_cm, p95_cm}, note, continuity {finite,
// first_non_finite_frame, max_rotation_step_deg, max_rotation_step_joint,
// max_rotation_step_frame, sign_flips, max_root_step_m, max_root_step_joint}, joint_limits
// {violations, worst_excess_deg, first (when any)}.
nlohmann::json MotionQualityJson(const Skeleton& skeleton, const MotionQuality& quality);

// The stored clips to measure, by name or "#id".
struct QualityRequest {
  std::vector<std::string> clips;
};

struct ClipQuality {
  StoredClip stored;
  MotionQuality quality;
};

// Each clip's quality, in the request's order; the first clip that is not found (kNotFound)
// or cannot be measured ends it.
Result<std::vector<ClipQuality>> MeasureQuality(Library& library, const QualityRequest& request);

// {"clips": [MotionQualityJson plus clip (its name) and frames, ...]}.
nlohmann::json QualityJson(const std::vector<ClipQuality>& measured);

}  // namespace motionkb
