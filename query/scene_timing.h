#pragma once
// The timing half of planning (docs/scene.md): what the library's motions of each type reach
// (speed, step, cadence ranges), each character's schedule along its path (when it leaves and
// reaches each point, at what speed), and the synchronization controller that adjusts the
// schedules so that the scene's constraints hold (arrive together, meet, start after) and no
// two characters collide. Schedules are pure data over the drawn polylines; query/plan.h bakes
// them into frames. Deterministic: the same inputs give the same schedule.

#include <glm/vec2.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/status.h"
#include "db/clip_index.h"
#include "query/scene.h"

namespace motionkb {

// What the library's cycles of one motion type (with a character's tag filter) reach: its
// walk and run cycles with a speed, of its main gait class (the one with the most cycles;
// walk on a tie), as the synthesis blends one class.
struct MotionRange {
  std::string motion;                           // the type as the scene names it
  size_t cycles = 0;                            // gait cycles found
  double min_speed = 0.0, max_speed = 0.0;      // m/s
  double typical_speed = 0.0;                   // m/s, the median cycle's
  double min_step = 0.0, max_step = 0.0;        // m
  double min_cadence = 0.0, max_cadence = 0.0;  // steps/min
  double max_turn_rate = 0.0;                   // rad/s, the largest |turn rate| of a cycle
};
// The range of one gait class, as synthesis blends one: with `speed` (a stretch that asks one),
// the class whose cycles reach it, else the one whose range is nearest; without, the type's main
// class (the most cycles; walk on a tie). So a group of walks and runs answers a 2.9 m/s
// stretch with its runs and an untimed one with its walks. kNotFound naming the type and the
// nearest existing groups when the library has no cycle of it with those tags.
Result<MotionRange> FindMotionRange(const ClipIndex& index, const std::string& motion,
                                    const std::vector<TagFilter>& tags,
                                    std::optional<double> speed = std::nullopt);

// The speed stretch `s` of `character` asks, as a hint for FindMotionRange's choice of gait
// class: its `speed`; else, when it lies in a span ending at an `arrive_at`, the mean speed
// the span's untimed stretches need (their length over the time its waits and its stretches
// with a speed leave); else none. A hint: starting and stopping take time it does not count.
std::optional<double> StretchSpeedHint(const SceneCharacter& character, size_t s);

// One stretch of a schedule. Times are scene seconds.
struct StretchSchedule {
  double depart = 0.0;  // leaves the previous point
  double arrive = 0.0;  // passes (or reaches) `to`
  double leave = 0.0;   // leaves `to` (arrive + wait, + any wait the sync added)
  double speed = 0.0;   // m/s along the stretch (its length / (arrive - depart))
  double length = 0.0;  // m, along the (corner-cut) path
  bool stops = false;   // comes to rest at `to` (a wait, the end, or a sync wait)
  // The corner at `to` (docs/scene.md, "Corners"): the route rounds it with an arc of this
  // radius that passes `cut` m from the point; 0 and 0 when the route goes through the point
  // (the last point, a stop, a straight continuation).
  double corner_radius = 0.0;  // m
  double cut = 0.0;            // m, <= 0.3 (<= 0.1 at a timed waypoint)
};
struct CharacterSchedule {
  std::string name;
  std::vector<glm::dvec2> points;          // start, then each stretch's `to`
  std::vector<StretchSchedule> stretches;  // one per path stretch
  double start_moving = 0.0;               // s: before it the start pose is held
  // The floor path the character walks: the points with their corners rounded (an arc is a
  // run of points 5 deg apart; stretch s ends at its arc's middle) and any step aside the sync
  // added. route_distance[i] is the distance along it from route[0] to route[i]; the stretches'
  // lengths add up to route_distance.back().
  std::vector<glm::dvec2> route;
  std::vector<double> route_distance;
  std::optional<double> end_face;        // rad: the heading to turn to at rest at the end (meet)
  std::vector<std::string> adjustments;  // what the sync changed and why, for the report
};

// Per character and stretch: speed from `speed`, or from the `arrive_at` times, or the type's
// typical speed; kInvalidArgument naming the character, the waypoint, the asked time and the
// feasible range when a timing is outside what `ranges` reach. `ranges[c][s]` is stretch s of
// character c.
Result<std::vector<CharacterSchedule>> ScheduleScene(
    const Scene& scene, const std::vector<std::vector<MotionRange>>& ranges);

// One character's schedule, as ScheduleScene makes it. `may_wait[k]` (when given): the
// character may also stop and wait at waypoint k to be on time (where the sync lets it yield;
// otherwise it waits only where it is at rest anyway: the start, unless it starts from a moving
// state, and points with a `wait`). A point where it may wait is not rounded.
Result<CharacterSchedule> ScheduleCharacter(const SceneCharacter& character,
                                            const std::vector<MotionRange>& ranges,
                                            const std::vector<bool>& may_wait);

// The synchronization controller: applies scene.sync and resolves conflicts (no two pelvises
// closer than 0.5 m unless a meet asks it; the lower priority yields by slowing, waiting or
// stepping aside by at most 0.5 m; the higher keeps its timing within 0.1 s). Changes
// *schedules in place; kInvalidArgument when the constraints cannot all hold, naming them.
Status SynchronizeSchedules(const Scene& scene, const std::vector<std::vector<MotionRange>>& ranges,
                            std::vector<CharacterSchedule>* schedules);

// Where a schedule puts the character at scene time t (on its polyline; before start_moving at
// the start, after the end at the end), for conflict search and tests.
glm::dvec2 ScheduledPosition(const CharacterSchedule& schedule, double t);
// The same as a distance along schedule.route, and the route's point at such a distance.
double ScheduledDistance(const CharacterSchedule& schedule, double t);
glm::dvec2 RoutePoint(const CharacterSchedule& schedule, double along);

}  // namespace motionkb
