#pragma once
// JSON views of a clip and what the library knows of it: its record, its skeleton, its feet
// and its analysis. Written once here for `motionkb show --json` and `GET /v1/clips/{id}`
// (docs/json-views.md, "The clip"). The service adds its own members around them ("etag",
// "links"), never renaming or dropping one.
//
// Where the CLI and the service used to spell a member differently, the service's spelling is
// kept (the HTTP API is public: api/service/openapi.json); members only the CLI had are here
// for both.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/clip_show.h"
#include "db/library.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/joint_limits.h"
#include "motion/skeleton.h"

namespace motionkb {

// A clip's (or a gait cycle's) facts, angles in degrees, unmeasured ones null: speed, stride,
// cadence, turn_rate_deg, travel_heading_deg, travel_direction_deg, vertical_range.
nlohmann::json FactsJson(const MotionFacts& facts);

// The analysis: version, gait and gait_class (the same; `gait` is the HTTP API's older name),
// feet (where the feet came from: none, names, override), note, leg_length, ground_height,
// facts (FactsJson) and the same facts flat beside it, speed_min, speed_max, facing_start_deg,
// facing_end_deg, turn_angle_deg, step_count, max_flight_seconds, contacts (their count),
// contact_spans ([{foot, first_frame, last_frame, step}]), segments ([{index, foot, first_frame,
// last_frame, gait, gait_class, facts}]). Feet are "left" or "right".
nlohmann::json AnalysisJson(const ClipAnalysis& analysis);

// The joints analysis follows for a skeleton: source, left_foot, left_toe, right_foot,
// right_toe, left_hip, right_hip, pelvis (joint names, "" for none), note.
nlohmann::json FeetJson(const Skeleton& skeleton, const SkeletonFeet& feet);

// A clip's record: ClipSummaryJson's members (app/json_views.h) and joint_count,
// has_translations, description, source_file, content_hash, frames_bytes, revision.
nlohmann::json ClipJson(const ClipInfo& info, int64_t revision);

// A joint's limits: null (free), or order (the Euler order, "ZXY") and min_deg, max_deg (per
// axis of that order, degrees).
nlohmann::json LimitsJson(const std::optional<JointLimits>& limits);

// A skeleton: id, name, joint_count, unit_scale, clip_count, joints ([{index, name, parent,
// offset [x, y, z] in metres, limits (null or {order, min_deg, max_deg})}]), end_sites
// ([{parent, offset}]).
nlohmann::json SkeletonJson(const Skeleton& skeleton, int64_t clip_count);

// A skeleton's record as lists show it (`skeleton ls --json`, GET /v1/skeletons): id, name,
// joint_count, unit_scale, clip_count, and joints and clips (joint_count and clip_count under
// the CLI's older names).
nlohmann::json SkeletonSummaryJson(const SkeletonInfo& info);

// The skeleton's joint names, in joint order.
nlohmann::json JointNamesJson(const Skeleton& skeleton);

// Everything `show` knows of a clip: ClipJson, and frames and seconds (frame_count and
// duration_seconds under the CLI's older names), skeleton (SkeletonJson), feet (FeetJson, or
// the message saying why they are unknown) and analysis (AnalysisJson, or null before the clip
// is analysed).
nlohmann::json ClipDetailJson(const ClipDetail& detail);

}  // namespace motionkb
