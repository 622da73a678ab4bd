#pragma once
// Limits on the work one input may cause. A few bytes can ask for a huge clip (a keyframe
// document at 454,545 fps, a glTF whose last key is at t = 20,000 s), so every reader and job
// that sizes an allocation from its input checks these first, and the error names the limit
// and the flag that raises it (`--max-fps` and the like, the same on `motionkb import` and
// `motionkb serve`). The defaults hold any real capture with room to spare.

#include <cstdint>
#include <string_view>

#include "base/status.h"

namespace motionkb {

struct WorkLimits {
  double max_fps = 1000.0;           // --max-fps: frames per second of a clip
  int64_t max_frames = 200'000;      // --max-frames: of one clip (1 h 51 min at 30 fps)
  int max_joints = 1000;             // --max-joints: of one skeleton
  int64_t max_samples = 20'000'000;  // --max-samples: frames x joints of a clip (320 MB)
  int64_t max_keys = 1'000'000;      // --max-keys: keys of one authored clip, all tracks

  // Each: InvalidArgument "WHAT: N fps is above the limit of M (--max-fps)" when over.
  Status CheckFps(double fps, std::string_view what) const;
  Status CheckJoints(int64_t joints, std::string_view what) const;
  // Frames and frames x joints; `frames` is a double so that a product of untrusted numbers
  // (duration x fps) is compared before it is converted to an integer.
  Status CheckFrames(double frames, int64_t joints, std::string_view what) const;
  Status CheckKeys(int64_t keys, std::string_view what) const;
};

}  // namespace motionkb
