#pragma once
// `motionkb bench bake`: baking keyframe clips through the B-splines (BakeKeyframeClip), with
// piecewise slerp/lerp between the same keys as the baseline, medians printed as JSON.

namespace motionkb {

struct BenchBakeArgs {
  double seconds = 3.0;  // duration of the keyframe clip (24 joints, 30 fps)
  int keys = 9;          // keys per joint and for the root, evenly spaced over the duration
  int repeat = 200;      // runs per measurement; the median is reported
};

int RunBakeBenchmark(const BenchBakeArgs& args);

}  // namespace motionkb
