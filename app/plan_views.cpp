#include "app/plan_views.h"

#include <utility>

#include "app/json_numbers.h"
#include "app/json_views.h"

namespace motionkb {
namespace {

using json_numbers::DegreesJson;
using json_numbers::Number;
using nlohmann::json;

json PointJson(glm::dvec2 p) { return json::array({Number(p.x), Number(p.y)}); }

json SegmentJson(const PlannedSegment& segment) {
  return {{"kind", segment.kind},
          {"motion", segment.motion},
          {"first_frame", segment.first_frame},
          {"last_frame", segment.last_frame},
          {"clip_ids", segment.clip_ids},
          {"weights", segment.weights},
          {"speed", Number(segment.speed)}};
}

json ScheduleJson(const CharacterSchedule& schedule) {
  json stretches = json::array();
  for (const StretchSchedule& s : schedule.stretches) {
    stretches.push_back({{"depart", Number(s.depart)},
                         {"arrive", Number(s.arrive)},
                         {"leave", Number(s.leave)},
                         {"speed", Number(s.speed)},
                         {"length", Number(s.length)},
                         {"stops", s.stops},
                         {"corner_radius", Number(s.corner_radius)},
                         {"cut", Number(s.cut)}});
  }
  return {{"start_moving", Number(schedule.start_moving)},
          {"stretches", std::move(stretches)},
          {"adjustments", schedule.adjustments}};
}

json WaypointJson(const WaypointReport& w) {
  const bool asked = w.asked_time >= 0.0;
  return {{"waypoint", w.waypoint},
          {"asked_time", asked ? Number(w.asked_time) : json(nullptr)},
          {"achieved_time", Number(w.achieved_time)},
          {"time_error", asked ? Number(w.achieved_time - w.asked_time) : json(nullptr)},
          {"closest_distance", Number(w.closest_distance)}};
}

json CharacterJson(const CharacterPlan& plan, double fps) {
  json segments = json::array();
  for (const PlannedSegment& s : plan.segments) segments.push_back(SegmentJson(s));
  json waypoints = json::array();
  for (const WaypointReport& w : plan.waypoints) waypoints.push_back(WaypointJson(w));
  json states = json::array();
  for (const CharacterState& s : plan.states) states.push_back(CharacterStateJson(s));
  const int frames = plan.clip.frame_count();
  json end = {{"stopped", plan.stopped}};
  if (!plan.states.empty()) {
    const CharacterState& last = plan.states.back();
    end["time"] = Number(last.time);
    end["position"] = PointJson(last.position);
    end["heading_deg"] = DegreesJson(last.heading);
  }
  return {
      {"name", plan.name},
      {"frames", frames},
      {"duration", frames > 0 ? Number((frames - 1) / fps) : json(0.0)},
      {"start_moving", Number(plan.schedule.start_moving)},
      {"segments", std::move(segments)},
      {"schedule", ScheduleJson(plan.schedule)},
      {"waypoints", std::move(waypoints)},
      {"deviation", {{"mean", Number(plan.mean_deviation)}, {"max", Number(plan.max_deviation)}}},
      {"end", std::move(end)},
      {"skate",
       {{"contacts", plan.skate.contacts},
        {"mean_cm", Number(plan.skate.mean_cm)},
        {"max_cm", Number(plan.skate.max_cm)},
        {"p95_cm", Number(plan.skate.p95_cm)},
        {"worst_source_cm", Number(plan.worst_source_skate_cm)}}},
      {"viewer", ViewerJson(plan.skeleton, plan.viewer)},
      {"states", std::move(states)}};
}

}  // namespace

json CharacterStateJson(const CharacterState& state) {
  return {{"time", Number(state.time)},
          {"position", PointJson(state.position)},
          {"heading_deg", DegreesJson(state.heading)},
          {"velocity", PointJson(state.velocity)},
          {"motion", state.motion},
          {"clip_id", state.clip_id},
          {"phase", Number(state.phase)},
          {"stretch", state.stretch}};
}

json PlanReportJson(const PlanResult& result) {
  json characters = json::array();
  for (const CharacterPlan& plan : result.characters) {
    characters.push_back(CharacterJson(plan, result.fps));
  }
  json pairs = json::array();
  for (const PairDistance& pair : result.pairs) {
    pairs.push_back({{"characters", {pair.a, pair.b}},
                     {"closest", Number(pair.closest)},
                     {"time", Number(pair.time)}});
  }
  return {{"fps", result.fps},
          {"characters", std::move(characters)},
          {"pairs", std::move(pairs)},
          {"sync", result.sync_errors},
          {"warnings", result.warnings}};
}

}  // namespace motionkb
