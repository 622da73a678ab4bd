#pragma once
// Starting from standing and stopping to standing (docs/locomotion.md): a walk fit to a
// distance in whole steps (query/step_control.h) that begins at rest, accelerates over its
// first step, slows over its last and ends at rest with both feet down.
//
// The standing pose is the cycle's double-support pose: the walk's first and last moving
// frames lie on foot-contact onsets, where the other foot is still down (a walk's feet are
// each down for more than half its cycle), and both feet are planted there. The motion between
// is the fit's, played along the same path with a time warp: the rate at which the fit's time
// passes rises from 0 to a constant (within a frame's rounding of 1) over the first step and
// falls back to 0 over the last, as a smoothstep, so that
// pose, velocity and acceleration are continuous at every switch (rest -> start -> walk ->
// stop -> rest). The path, the step count and the end point are the fit's, exactly; the feet
// stay planted because every output frame shows a pose of the fit (interpolated between two
// of its frames), and where the slow push-off of the first step and the slow landing of the
// last would let a foot slide while it looks down, it is held still (query/foot_planting.h).
// The first and last steps keep the cycle's length (a person's first step is often shorter);
// only their timing changes. Ramps over two steps were tried: holding the slower push-off
// and letting it go stepped the knee 7 deg per frame more than the even walk, so one step it is.
//
// A planner (issue 12) calls the job with a cycle and a StepRequest; a standing pose taken from
// a stationary take of the library is not used yet (its feet stand side by side, the cycle's
// staggered: joining them needs a step of its own).

#include "query/step_control.h"

namespace motionkb {

struct StartStopResult {
  StepResult walk;  // the fit at its even pace (walk.clip without hold), as FitSteps made it
  Clip clip;        // the result: rest, start, walk, stop, rest
  int rest_frames_before = 0;  // frames 0..rest_frames_before - 1 hold the standing pose
  int moving_frames = 0;       // then the warped walk, its first and last frame at rest
  int rest_frames_after = 0;   // then the final pose held
  double cruise_rate = 1.0;    // the fit's seconds per output second between the ramps
  double start_seconds = 0.0;  // s of output over which the body accelerates (0: no start)
  double stop_seconds = 0.0;   // s over which it slows to rest (0: no stop)
  double arrival_time = 0.0;   // s, frame 0 to the first frame of the final rest
  // Measured on the frames (the pelvis's floor path, forward kinematics).
  double travelled = 0.0;    // m, first to last frame
  double end_error = 0.0;    // m, |travelled - distance|
  double lateral = 0.0;      // m, the path's largest distance from the start-to-end line
  double peak_speed = 0.0;   // m/s, the pelvis's largest floor speed between two frames
  double start_speed = 0.0;  // m/s, its mean floor speed over the first 0.5 s
  double end_speed = 0.0;    // m/s, over the last 0.5 s
};

struct StartStopJob {
  const PreparedCycle* cycle = nullptr;  // a walk (both feet down at each contact onset)
  // The distance, steps, ranges and time as FitSteps takes them; with a time, the fit's walk
  // arrives then and the ramps add to it. Its hold_seconds is not used (rest_after is).
  StepRequest steps;
  bool from_standing = true;  // start at rest
  bool to_standing = true;    // stop to rest
  double rest_before = 0.5;   // s standing before the start, with from_standing (>= 0)
  double rest_after = 0.5;    // s standing after the stop (>= 0)

  // kInvalidArgument when there is no cycle, neither end is at rest, a rest is negative or not
  // finite, or the given number of steps is fewer than the start and the stop take (one each);
  // kFailedPrecondition when the cycle has no double-support pose to stand in (a run: each foot is
  // down for less than half its cycle).
  Status Validate() const;
  // Validate(), then FitSteps (its errors as it gives them; kInvalidArgument when the steps it
  // chose are fewer than the start and the stop take), then the warp.
  Result<StartStopResult> Run() const;
};

}  // namespace motionkb
