#pragma once
// Synthetic gait with known ground truth, for testing the analysis: a simple humanoid
// (pelvis, spine, two legs with knee, ankle and toe) walking or running along a straight or
// circular path, facing along it or at an angle to it (backward, sideways), with pelvis sway,
// bob and yaw. The feet are planted exactly still during each contact and swing smoothly
// between contacts, so contact onsets, strides and cadence are known by construction.
//
// Conventions as everywhere: metres, seconds, radians, Y up, heading = atan2(x, z), the rest
// pose faces +Z so the character's left is +X, positive turn rate turns left.

#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb::testing {

struct GaitSpec {
  bool run = false;               // false: walk (double support); true: run (flight phases)
  double speed = 1.3;             // m/s along the path
  double cadence = 110.0;         // steps per minute (two per gait cycle)
  double turn_rate = 0.0;         // rad/s, positive = curving left
  double travel_direction = 0.0;  // rad, travel relative to facing: 0 forward, pi backward,
                                  // +pi/2 to the left
  double initial_heading = 0.0;   // rad, facing at t = 0
  double seconds = 6.0;
  double fps = 30.0;
  double duty = 0.0;        // fraction of a cycle each foot is down; 0: 0.62 walk, 0.34 run
  double step_width = 0.1;  // m between the feet's lines (each foot half of it off centre)
  double sway = 0.025;      // m, pelvis side-to-side amplitude
  double bob = 0.02;        // m, pelvis up-and-down amplitude
  double yaw = 0.07;        // rad, pelvis yaw oscillation amplitude
  double scale = 1.0;       // multiplies every length (a child, a giant)
  // Start and stop: over the first and last ramp_seconds the gait slows to ramp_low of its
  // pace (time runs slower: shorter speed and cadence, same strides). 0: steady throughout.
  // The truth below (speed, cadence) is then the steady middle's.
  double ramp_seconds = 0.0;
  double ramp_low = 0.25;
  // Joint names of the feet and toes (to exercise detection).
  std::string left_foot = "LeftFoot", right_foot = "RightFoot";
  std::string left_toe = "LeftToeBase", right_toe = "RightToeBase";
};

struct SyntheticGait {
  Skeleton skeleton;
  Clip clip;
  // Ground truth.
  std::vector<int> left_onsets, right_onsets;  // contact onset frames inside the clip (> 0)
  std::vector<int> left_liftoffs, right_liftoffs;
  double speed = 0.0;      // m/s
  double stride = 0.0;     // m: median distance between successive contacts of one foot
  double cadence = 0.0;    // steps per minute
  double turn_rate = 0.0;  // rad/s
  double travel_direction = 0.0;
  double leg_length = 0.0;  // m (thigh + shank)
};

SyntheticGait MakeGait(const GaitSpec& spec);

// Standing still for `seconds`, swaying and shifting weight without stepping.
SyntheticGait MakeStanding(double seconds, double fps = 30.0);

// Two-footed jumps in place: `jumps` of them, each with `flight` seconds in the air and the
// pelvis rising `rise` metres.
SyntheticGait MakeJumps(int jumps, double flight = 0.45, double rise = 0.25, double fps = 30.0);

// The humanoid alone (13 joints), with foot and toe names from `spec`.
Skeleton SyntheticHumanoid(const GaitSpec& spec = {});

}  // namespace motionkb::testing
