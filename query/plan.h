#pragma once
// Planning a scene (docs/scene.md): the synchronization controller's schedules
// (query/scene_timing.h) baked into frames with the library's motions: phase-aligned
// synthesis along straight stretches and curves, turns at corners, transitions between motion
// types, start from standing and stop to standing, all with the feet planted. Frame 0 is scene
// time 0; a character that starts later holds its start pose. Deterministic.

#include <string>
#include <vector>

#include "base/work_limits.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/clip.h"
#include "motion/skeleton.h"
#include "query/motion_quality.h"
#include "query/scene.h"
#include "query/scene_timing.h"

namespace motionkb {

// One piece of a character's motion, for the report.
struct PlannedSegment {
  std::string kind;                     // "cycle", "turn", "transition", "start", "stop", "stand"
  std::string motion;                   // the motion type
  int first_frame = 0, last_frame = 0;  // of the character's clip
  std::vector<int64_t> clip_ids;        // the library clips used
  std::vector<double> weights;          // their blend weights (sum 1), when blended
  double speed = 0.0;                   // m/s asked
};

// What the written frames do at one waypoint (measured, query/scene_measures.h).
struct WaypointReport {
  int waypoint = 0;
  double asked_time = -1.0;     // s; -1 when not asked
  double achieved_time = 0.0;   // s, the pelvis's closest approach
  double closest_distance = 0;  // m
};

struct CharacterPlan {
  std::string name;
  Skeleton skeleton;
  Clip clip;                   // the whole scene, frame 0 = scene time 0
  CharacterSchedule schedule;  // as synchronized
  std::vector<PlannedSegment> segments;
  std::vector<CharacterState> states;  // one per whole second of scene time, and the last frame
  // Measured from the frames, as an outside judge would (query/scene_measures.h).
  std::vector<WaypointReport> waypoints;
  double mean_deviation = 0.0, max_deviation = 0.0;  // m, smoothed pelvis against the path
  bool stopped = false;  // at rest within 0.1 m of the last point (end = stop)
  SkateReport skate;
  double worst_source_skate_cm = 0.0;  // cm, the worst single contact of the source clips:
                                       // no contact of `skate` should exceed it by 1 cm
  AgainstSources viewer;               // facing and rotation steps against the sources
};

struct PairDistance {
  std::string a, b;
  double closest = 0.0;  // m, between the pelvises
  double time = 0.0;     // s, when
};

struct PlanResult {
  double fps = 30.0;
  std::vector<CharacterPlan> characters;  // in the scene's order
  std::vector<PairDistance> pairs;        // every pair, closest approach
  std::vector<std::string> sync_errors;   // per constraint: what it achieved
  std::vector<std::string> warnings;
};

struct PlanJob {
  const Scene* scene = nullptr;
  Library* library = nullptr;        // read only
  const ClipIndex* index = nullptr;  // of `library`
  WorkLimits limits;                 // each character's frames
  PlanResult* output = nullptr;

  // The scene's own Validate(), and the pointers.
  Status Validate() const;
  // Validate(), ranges, schedules, synchronization, baking, measuring. Errors name the
  // character and the waypoint; on an error *output is untouched.
  Status Run() const;
};

}  // namespace motionkb
