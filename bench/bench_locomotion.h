#pragma once
// `motionkb bench synth`: sweeps speed targets across a gait's covered range (and turn-rate
// targets across its turn range), synthesizes each, measures the result with the clip
// analysis and prints the errors (max, median) and timings as JSON: the phase-aligned blend of
// a one-second cycle from three sources, beside a baseline of sampling and blending the same
// three sources without phase alignment, root handling or foot planting.

#include <string>
#include <vector>

namespace motionkb {

struct BenchSynthArgs {
  std::string library;  // an existing library
  std::vector<std::string> types = {"walk"};
  std::vector<std::string> tags;  // k=v
  int targets = 10;               // speed targets (and turn targets)
  double duration = 4.0;          // s of each synthesized motion in the sweep
  int repeat = 200;               // timing runs (median reported)
};

int RunSynthBenchmark(const BenchSynthArgs& args);

}  // namespace motionkb
