#pragma once
// `motionkb bench blend`: the cost of sampling a pose, blending four poses and sampling +
// blending + forward kinematics, as median ns/op over repeated batches, each beside a
// baseline measured in the same run (docs/blending.md lists the figures).

#include <string>

namespace motionkb {

struct BenchBlendArgs {
  std::string dir;  // BVH folder holding the Bandai clips ("" : $MOTIONKB_MOCAP_DIR, else none)
  int repeat = 31;  // batches per measurement; the median batch is reported
};

int RunBlendBenchmark(const BenchBlendArgs& args);

}  // namespace motionkb
