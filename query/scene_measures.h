#pragma once
// A plan judged as an outside viewer would, from the written frames only (docs/scene.md,
// "Measures"): the pelvis's floor position is the character's position. Used by the plan's
// report and by the tests; nothing here trusts what the planner meant to do.

#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"
#include "motion/skeleton.h"
#include "query/plan.h"
#include "query/scene.h"

namespace motionkb {

// The pelvis (the motion carrier's hips, motion/motion_carrier.h) on the floor, per frame.
Result<std::vector<glm::dvec2>> PelvisFloorTrack(const Skeleton& skeleton, const Clip& clip);

// Fills plan->waypoints (closest approach and its time, per waypoint), the deviation (the
// pelvis smoothed over 1 s against the drawn polyline, on samples more than 1 m from corners
// sharper than 30 deg and 0.7 m from the ends) and `stopped` (< 0.1 m/s over the last 0.5 s,
// within 0.1 m of the last point), from plan->clip and plan->skeleton.
Status MeasureCharacter(const SceneCharacter& character, double fps, CharacterPlan* plan);

// The closest approach of every pair of characters (frames at the same scene time).
Result<std::vector<PairDistance>> MeasurePairs(std::span<const CharacterPlan> characters,
                                               double fps);

}  // namespace motionkb
