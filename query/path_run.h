#pragma once
// One run of a baked character (docs/scene.md, "How a plan is baked"): the stretches between two
// rests made as one straight motion from the library's cycles (start from standing, whole steps,
// crossfades where the motion type or gait changes, stop to standing), its travel frame (the
// carrier's floor path smoothed over 1 s: distance along, sway across, heading) and the time
// warp that puts it on its scheduled times. query/path_motion.h bends runs onto the route.

#include <memory>
#include <string>
#include <vector>

#include "base/status.h"
#include "base/work_limits.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "motion/clip.h"
#include "motion/skeleton.h"
#include "query/motion_quality.h"
#include "query/path_curve.h"
#include "query/scene.h"
#include "query/scene_timing.h"
#include "query/synthesis.h"

namespace motionkb {

// Monotone piecewise cubic (Fritsch-Carlson) through increasing (t, tau) keys: the time warp
// of a run, continuous in rate so that a waypoint passed on time does not jolt the pace. After
// the last key it goes on at the last slope.
struct MonotoneWarp {
  std::vector<double> t, tau, slope;
  void Build();  // the slopes, from t and tau
  double At(double x) const;
};

// One library cycle chosen for a motion type at a speed, with the clip it lives in.
struct ChosenCycle {
  std::unique_ptr<LoadedCycles> loaded;
  WeightedSegment source;
  const PreparedCycle& cycle() const { return loaded->cycles.front(); }
  bool is_walk() const { return source.gait == GaitClass::kWalk; }
};

// One piece of a run's straight motion, for the report and the states.
struct PieceSpan {
  std::string kind, motion;
  double tau0 = 0.0, tau1 = 0.0;  // s of the run's clip
  int64_t clip_id = 0;
  double speed = 0.0;
};

// A run: the stretches first..last between two rests, as one straight clip (lifted onto its
// motion carrier) and the keys that time it. Its travel frame, per frame: the carrier's floor
// path smoothed over kTravelWindow (the sway of a step cancels), the distance along that path,
// its heading, and the raw carrier's offset from it along and across. Bending onto the scene's
// path maps this frame onto the path's, so a fit that drifts or a transition that kinks its
// travel by a few degrees still follows the path.
struct StraightRun {
  int first = 0, last = 0;
  bool stops = true;
  Skeleton skeleton;
  Clip clip;                    // lifted
  std::vector<double> along;    // per frame: m along the smoothed path, plus the raw offset along
  std::vector<double> lateral;  // m, the raw carrier's offset to the left of the smoothed path
  std::vector<double> travel;   // rad, the smoothed path's heading
  MonotoneWarp warp;            // scene time -> clip time
  std::vector<PieceSpan> pieces;
  double s_start = 0.0;  // arc length of the run's first point
  int carrier = 0;       // the motion carrier the clip was lifted from
  Clip reference;        // the unlifted fit's first frame: the static joints above the carrier
};

// What baking one character's runs shares: its inputs, the walked route, what it warns of and
// every cycle it used (alive until the bake ends: the fits point into them).
struct RunContext {
  Library& library;
  const ClipIndex& index;
  WorkLimits limits;
  std::vector<int> keyed_waypoints;  // PathBakeJob::keyed_waypoints
  const SceneCharacter& character;
  const CharacterSchedule& schedule;
  PathCurve curve;
  std::vector<double> point_s;  // per path point (the start first): its arc length on `curve`
  std::vector<std::string> warnings;
  double worst_source_skate_cm = 0.0;
  double worst_source_contact_cm = 0.0;
  std::vector<BodyMotion> source_motions;  // per cycle used: its body motion (viewer measures)
  std::vector<std::unique_ptr<ChosenCycle>> cycles;  // every cycle used, alive to the end
};

// The straight motion of the run of stretches first..last (ending at rest when `stops`), its
// travel frame and its keys. Errors name the character and the stretch.
Result<StraightRun> BuildRun(RunContext& c, int first, int last, bool stops);

// A per-frame value of a run at clip time tau, linear between frames.
double AtTime(const std::vector<double>& values, double fps, double tau);

// "character 'A' stretch 2", and a status with that in front of its message.
std::string Where(const RunContext& c, int stretch);
Status Prefixed(const Status& s, const std::string& where);

}  // namespace motionkb
