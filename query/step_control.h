#pragma once
// Step control, the paper's step manager (docs/locomotion.md): a locomotion cycle and a
// distance D become a motion that covers D in a whole number of steps N. N is given, or
// chosen so that the step length D / N stays inside the allowed range and is nearest the
// cycle's own; the cycle is then retimed to end exactly on the N-th onset (a time warp of at
// most half a frame) and its travel scaled (stride scaling, with the feet planted by IK) so
// that the pelvis ends D from where it started, within 2 cm.

#include "db/work_limits.h"
#include "query/locomotion_blend.h"

namespace motionkb {

struct StepRequest {
  double distance = 0.0;       // m, > 0: floor-plane distance from start to end (the chord)
  int steps = 0;               // N; 0: choose
  double min_step = 0.0;       // m: shortest allowed step; 0: 0.8 x the cycle's
  double max_step = 0.0;       // m: longest allowed step; 0: 1.2 x the cycle's
  double hold_seconds = 0.25;  // the stop: the last pose (on the N-th onset) is held this long
  WorkLimits limits;           // the output's frames (N steps at the cycle's cadence and fps)
};

struct StepResult {
  Clip clip;
  int steps = 0;              // N
  double step_length = 0.0;   // m, D / N
  double cycle_step = 0.0;    // m, the cycle's own step (half its stride)
  double travel_scale = 1.0;  // stride scaling applied
  double time_scale = 1.0;    // retiming applied
  double travelled = 0.0;     // m, pelvis start-to-end floor distance of the result
  double end_error = 0.0;     // m, |travelled - D|
  BlendInfo info;
};

// kInvalidArgument when D is not positive, N is negative, or the step range is empty or
// cannot hold D in whole steps (the message names the range).
Result<StepResult> FitSteps(const PreparedCycle& cycle, const StepRequest& request);

}  // namespace motionkb
