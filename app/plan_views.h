#pragma once
// The report of a plan (query/plan.h PlanResult) as JSON, written once for `motionkb plan
// --json`, the JSON output file and POST /v1/plan (docs/scene.md, "The report"). Spelled as
// every view is (docs/json-views.md): angles `*_deg`, lengths m, times s, floor points [x, z],
// a value not measured null.

#include <nlohmann/json.hpp>

#include "query/plan.h"
#include "query/scene.h"

namespace motionkb {

// time, position [x, z], heading_deg, velocity [vx, vz], motion, clip_id, phase, stretch: what
// a scene's start {"state": ...} reads back (app/scene_document.h), so a plan can be continued
// from any reported second.
nlohmann::json CharacterStateJson(const CharacterState& state);

// fps, characters [{name, frames, duration, start_moving, segments [{kind, motion,
// first_frame, last_frame, clip_ids, weights, speed}], schedule {stretches [{depart, arrive,
// leave, speed, length, stops, corner_radius, cut}], adjustments}, waypoints [{waypoint,
// asked_time (null when not asked), achieved_time, time_error (null when not asked),
// closest_distance}], deviation {mean, max}, end {stopped, time, position, heading_deg},
// skate {contacts, mean_cm, max_cm, p95_cm, worst_source_cm}, viewer (app/json_views.h
// ViewerJson), states [CharacterStateJson]}], pairs [{characters [a, b], closest, time}],
// sync [per constraint what it achieved], warnings.
nlohmann::json PlanReportJson(const PlanResult& result);

}  // namespace motionkb
