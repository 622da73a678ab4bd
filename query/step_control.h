#pragma once
// Step control, the paper's step manager (docs/locomotion.md): a locomotion cycle and a
// distance D become a motion that covers D in a whole number of steps N along a straight line.
// The cycle's own turn is removed (a repeated cycle that turns 3 deg/s would otherwise draw an
// arc, and the chord D would need a longer stride than the one reported). N is given, or chosen
// so that the step length D / N stays inside the allowed range; with a target time T the
// cadence 60 N / T must stay inside the allowed cadence range too, and N is chosen to change
// stride and cadence together as little as possible. The cycle is then retimed (to end on the
// N-th onset on a whole frame, or at T) and its travel scaled (stride scaling, with the feet
// planted by IK) so that the pelvis ends D from where it started, within 2 cm. What the
// result really does (step, stride, cadence, scales, its distance from the straight line) is
// reported; a result whose real step would leave the step range is refused, never returned.

#include <glm/vec2.hpp>
#include <vector>

#include "base/work_limits.h"
#include "query/locomotion_blend.h"

namespace motionkb {

struct StepRequest {
  double distance = 0.0;  // m, > 0: floor-plane distance from start to end (a straight line)
  int steps = 0;          // N; 0: choose
  double min_step = 0.0;  // m: shortest allowed step; 0: 0.8 x the cycle's
  double max_step = 0.0;  // m: longest allowed step; 0: 1.2 x the cycle's
  // s, > 0: the N-th onset (arrival, before the hold) falls this long after frame 0, within
  // half a frame; 0: at the cycle's own cadence.
  double time = 0.0;
  double min_cadence = 0.0;    // steps/min, with `time`; 0: 0.8 x the cycle's
  double max_cadence = 0.0;    // steps/min, with `time`; 0: 1.2 x the cycle's
  double hold_seconds = 0.25;  // the stop: the last pose (on the N-th onset) is held this long
  WorkLimits limits;           // the output's frames (N steps at the cycle's cadence and fps)
};

struct StepResult {
  Clip clip;
  int steps = 0;               // N
  double step_length = 0.0;    // m, D / N (asked)
  double cycle_step = 0.0;     // m, the cycle's own step: half its travel per cycle, turn removed
  double cycle_cadence = 0.0;  // steps/min of the cycle
  double min_step = 0.0, max_step = 0.0;        // m, the step range in effect
  double min_cadence = 0.0, max_cadence = 0.0;  // steps/min, the cadence range in effect
  double travel_scale = 1.0;                    // stride scaling applied
  double time_scale = 1.0;                      // retiming applied (> 1: slower)
  double removed_turn = 0.0;                    // rad/s: the cycle's own turn rate, removed
  // What the result does, from its blended cycle: step = stride / 2 = cycle_step x
  // travel_scale; cadence = 120 / its cycle's duration.
  double step = 0.0;     // m
  double stride = 0.0;   // m
  double cadence = 0.0;  // steps/min
  double time = 0.0;     // s, frame 0 to the N-th onset (the last moving frame)
  // Measured on the frames with forward kinematics (the pelvis's floor path).
  double travelled = 0.0;  // m, start-to-end floor distance of the moving frames
  double end_error = 0.0;  // m, |travelled - D|
  double lateral = 0.0;    // m, the path's largest distance from the start-to-end line
  BlendInfo info;
};

// What the pelvis's floor path over frames [0, last] of a clip does, from forward kinematics.
struct FloorPath {
  std::vector<glm::dvec2> points;  // (x, z) per frame 0..last
  double travelled = 0.0;          // m, start-to-end distance
  double lateral = 0.0;            // m, the largest distance of a frame from the start-to-end line
};
// kInvalidArgument when `last` or `pelvis` is outside the clip, or the clip does not fit.
Result<FloorPath> MeasureFloorPath(const Skeleton& skeleton, const Clip& clip, int pelvis,
                                   int last);

// kInvalidArgument when D is not positive, N is negative, T is negative, a range is empty, or
// no whole number of steps (or the given N) fits D in the step range and, with T, the cadence
// range (the message names the ranges and what was asked).
Result<StepResult> FitSteps(const PreparedCycle& cycle, const StepRequest& request);

}  // namespace motionkb
