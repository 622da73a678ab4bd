#pragma once
// Baking one character's schedule into frames (docs/scene.md, "How a plan is baked"). The
// motion is first made along a straight line, run by run (a run: the stretches between two
// rests): from standing (query/start_stop.h) with whole steps fitted to the run's length and
// time (query/step_control.h), from one library gait cycle per motion type chosen at the
// stretch's speed (query/synthesis.h ChooseSources), with a phase-aligned transition
// (query/transition.h) where the motion type changes, and stopping to standing where the
// character rests. The straight motion is then played in scene time through a monotone time
// warp that puts the pelvis on every waypoint at its scheduled time, and bent onto the path:
// each frame's body is moved rigidly so that the pelvis's distance along the straight line
// becomes its arc length along the path (query/path_curve.h, corners rounded) and its forward
// direction the path's tangent; sideways sway stays sideways. On straight stretches that move
// is one rigid motion for the whole stretch (the feet stay where the fit planted them); on the
// arcs it turns with the path, and the feet are planted again (query/foot_planting.h) during
// the contacts the straight motion has. Rests turn the standing body about the pelvis to the
// next heading (or `face`). The pelvis (the motion carrier's hips, motion/motion_carrier.h) is
// what follows the path, so a static root above it (Bandai's joint_Root) stays where it is.
// Deterministic: the same inputs give the same frames.

#include <string>
#include <vector>

#include "base/work_limits.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "query/motion_quality.h"
#include "query/plan.h"
#include "query/scene.h"
#include "query/scene_timing.h"

namespace motionkb {

// What baking one character gives.
struct CharacterBake {
  Skeleton skeleton;
  Clip clip;  // frame 0 = scene time 0, `frames` frames
  std::vector<PlannedSegment> segments;
  std::vector<CharacterState> states;      // one per whole second, and the last frame
  double worst_source_skate_cm = 0.0;      // mean per contact over each source clip, the worst
  double worst_source_contact_cm = 0.0;    // the worst single contact of the source clips
  std::vector<BodyMotion> source_motions;  // per source cycle used: what a viewer sees of it
  std::vector<std::string> warnings;
};

struct PathBakeJob {
  const SceneCharacter* character = nullptr;
  const CharacterSchedule* schedule = nullptr;  // one stretch per path stretch
  Library* library = nullptr;                   // read only
  const ClipIndex* index = nullptr;             // of `library`
  double fps = 30.0;                            // the scene's
  int frames = 0;  // frames to write (the scene's end); 0: up to the schedule's last leave
  // Waypoints passed at exactly their scheduled time besides those with `arrive_at` and the
  // rests (PlanJob: those a sync constraint names). Between them the motion keeps its own
  // pace: a start from standing takes longer than the schedule's constant speed.
  std::vector<int> keyed_waypoints;
  WorkLimits limits;
  CharacterBake* output = nullptr;

  // kInvalidArgument naming the character when a pointer is null, the schedule does not match
  // the path, its times are not finite or decrease, or fps is not in (0, 240].
  Status Validate() const;
  // Validate(), then the bake; errors name the character and the stretch (a motion type the
  // library lacks, a step fit that cannot be made). On an error *output is untouched.
  Status Run() const;
};

}  // namespace motionkb
