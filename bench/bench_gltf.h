#pragma once
// `motionkb bench gltf`: GLB export (with the mannequin) and GLB import of a synthetic clip,
// medians printed as JSON.

#include "importers/imported_motion.h"

namespace motionkb {

struct BenchGltfArgs {
  int frames = 1000;  // frames of the synthetic clip (24 joints, 30 fps)
  int repeat = 50;    // runs per measurement; the median is reported
};

// The benchmark's input: a 24-joint humanoid in metres (end sites on its five leaves) walking
// along +Z for `frames` frames at 30 fps, every joint swinging on its own sine.
ImportedMotion MakeBenchmarkClip(int frames);

int RunGltfBenchmark(const BenchGltfArgs& args);

}  // namespace motionkb
