#pragma once
// JSON views: the JSON of each object the command line (--json) and the service both answer
// with, written once here so that a fact is spelled the same everywhere (issue 13).
// docs/json-views.md lists every field. The command line and the service call these; the
// service includes no CLI header. A caller may add members of its own around a view (the
// service's "links", the CLI's "output"), never rename or drop one.
//
// Spelling: a clip is "clip" (its name) with "clip_id"; angles are "..._deg" and turn rates
// "turn_rate_deg" (degrees per second); a fact that was not measured is null.

#include <array>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "app/library_import.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/joint_limits.h"
#include "query/search.h"
#include "query/synthesis.h"

namespace motionkb {

// {"key": "value", ...}
nlohmann::json TagsJson(const std::map<std::string, std::string>& tags);

// A group and its subtree: path, name, description, clips, own_clips, frames, seconds,
// children (the same, sorted by name).
nlohmann::json GroupJson(const GroupNode& node);

// A clip as lists show it: id, name, group, skeleton_id, frame_count, fps, duration_seconds,
// tags.
nlohmann::json ClipSummaryJson(const ClipInfo& info);

// An index entry's facts (db/clip_index.h Fact, in the index's units turned into the view's):
// speed, stride, cadence, turn_rate_deg, travel_heading_deg, travel_direction_deg, duration.
nlohmann::json FactsJson(const std::array<float, kFactCount>& facts);

// One search hit: rank (1 = best), score, kind ("clip" or "segment"), clip, clip_id, group,
// segment (-1 for a clip), first_frame, last_frame, gait_class, facts (FactsJson).
nlohmann::json SearchHitJson(const SearchHit& hit, int rank);

// A search's answer: matched, hits, unknown_types ([{"type", "nearest": [group, ...]}], the
// query's types no group has).
nlohmann::json SearchResultJson(const SearchResult& result);

// The hint for a type no group has: "no group is of type 'wlak'; the nearest are 'walk',
// 'bandai/walk-back'" (or "...; the library has no groups").
std::string UnknownTypeMessage(const UnknownType& unknown);

// One synthesis source: clip, clip_id, segment, first_frame, last_frame, speed,
// turn_rate_deg, weight.
nlohmann::json SynthSourceJson(const WeightedSegment& source);

// What synthesis did: gait_class, target {speed, turn_rate_deg}, coverage {cycles, speed_min,
// speed_max, turn_rate_min_deg, turn_rate_max_deg}, sources, measured {speed, turn_rate_deg,
// speed_error_pct, turn_rate_error_deg}, correction {rounds, time_scale, travel_scale,
// extra_turn_deg_per_cycle}, cycle {duration, stride, cadence}, frames, fps, foot_skate_cm
// {mean, max, contacts, worst_source_mean}.
nlohmann::json SynthesisJson(const SynthesisRequest& request, const SynthesisResult& result);

// The line `import` prints for a file whose clips left their joint limits, "" for one that did
// not: "walk.bvh: 12 joint angles outside their limits (stored as they are); first: clip
// 'walk': joint 'LeftLeg' frame 3: x angle 171.3 deg outside -5..150 deg".
std::string LimitSummary(const FileReport& file, LimitPolicy policy);

// Adds "limit_violations", "first_violation" and "clamped" to a file's JSON entry (when any).
void AddLimitFields(const FileReport& file, nlohmann::json& entry);

// Shows a path or a message as the caller's user knows it (the service names uploaded files
// as the client sent them, never by their temporary copies); identity when empty.
using ShownText = std::function<std::string(std::string)>;

// An import's report: files, clips, unchanged, failed, frames, bytes, seconds, stopped_early,
// committed, limits (the policy), error (when not committed), results: per file {file, ok,
// bytes, and when ok clip, clips, group, frames, unchanged, notes (with LimitSummary's line),
// limit_violations, first_violation, clamped; else error}.
nlohmann::json ImportReportJson(const ImportReport& report, LimitPolicy policy,
                                const ShownText& shown = {});

// What a viewer sees of a job's result against its sources (query/motion_quality.h
// AgainstSources), angles in degrees: facing_vs_travel_deg (median, p95, max, max_frame,
// frames, sources_median, sources_max), facing_step_deg (max, frame, sources_max),
// joint_step_deg (joint: the one furthest over its sources, max, sources_max, joints_over),
// worse_than_sources and warnings. The synth answer of the command line and the service.
nlohmann::json ViewerJson(const Skeleton& skeleton, const AgainstSources& viewer);

}  // namespace motionkb
