#pragma once
// Retiming: a clip played slower or faster along the same path. Every frame becomes a key of
// the interpolating cubic B-splines (motion/bspline.h, docs/authoring.md), which are resampled at
// the clip's own frame rate over the new duration. The root follows the same curve, so the
// path and its end point stay; only the timing changes.

#include "base/status.h"
#include "base/work_limits.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct RetimeOptions {
  // During each contact of the source (AnalyzeClip, default options, feet from joint names),
  // from its first to its last frame scaled to the new timing, the planted point (the ankle,
  // the toe once the source's heel lifts) follows the source's, linearly interpolated between
  // source frames, by IK. Nothing happens without feet.
  bool plant_feet = true;
  WorkLimits limits;  // the output's frames (new duration x fps)
};

// The clip spread over `new_duration` seconds at the same fps: round(new_duration * fps) + 1
// frames, output frame g showing source time duration * g / (frames - 1) (so the first and
// last frames are the source's). Rotations through RotationSpline (joints whose consecutive
// frames are too far apart for it fall back to slerp between frames), root positions and
// animated translations through PositionSpline, both with natural ends. Name, group, skeleton,
// tags, description and source file are kept; id and content hash are cleared (the frames no
// longer match the source file). kInvalidArgument for an invalid clip or a new_duration that
// is not positive and finite or asks for more than 10^7 frames.
Result<Clip> RetimeClip(const Clip& clip, const Skeleton& skeleton, double new_duration,
                        const RetimeOptions& options = {});

}  // namespace motionkb
