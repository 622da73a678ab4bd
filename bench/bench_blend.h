#pragma once
// `motionkb bench blend`: the cost of sampling a pose, blending four poses and sampling +
// blending + forward kinematics, as median ns/op over repeated batches, each beside a
// baseline measured in the same run (docs/blending.md lists the figures).

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct BenchBlendArgs {
  std::string dir;  // BVH folder holding the Bandai clips ("" : $MOTIONKB_MOCAP_DIR, else none)
  int repeat = 31;  // batches per measurement; the median batch is reported
};

// What every section measures on: the Bandai walk (dataset-1_walk_normal_001.bvh) when the
// folder holds it, else a synthetic 24-joint walking clip.
struct BlendBenchInput {
  std::string name;  // the file or "synthetic 24-joint walk"
  Skeleton skeleton;
  Clip clip;
};

// Nanoseconds per call of `op`: `batch` calls per batch, `repeat` batches, the median batch.
double MedianNsPerOp(const std::function<void()>& op, int batch, int repeat);

// Another section of the report, added by another module (e.g. phase-aligned synthesis):
// returns a JSON object printed under `name`. Register before RunBlendBenchmark runs.
using BlendBenchSection = std::function<nlohmann::json(const BlendBenchInput&, int repeat)>;
void AddBlendBenchSection(std::string name, BlendBenchSection section);

int RunBlendBenchmark(const BenchBlendArgs& args);

}  // namespace motionkb
