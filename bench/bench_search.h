#pragma once
// `motionkb bench search` and `motionkb bench analyze`: search latency and analysis cost,
// printed as JSON (medians, p50/p99), each beside an in-same-run baseline.

#include <cstdint>
#include <string>

#include "db/library.h"

namespace motionkb {

struct BenchSearchArgs {
  std::string library;  // an existing library to measure ("" : none)
  int synthetic = 0;    // segments of a synthetic library to build and measure (0: none)
  int queries = 200;    // distinct queries per library
  int repeat = 20;      // runs of each query
};

struct BenchAnalyzeArgs {
  std::string dir;  // BVH files
  int repeat = 5;   // runs; the median is reported
};

int RunSearchBenchmark(const BenchSearchArgs& args);
int RunAnalysisBenchmark(const BenchAnalyzeArgs& args);

// Fills `library` (in one transaction) with tiny clips carrying synthetic analyses: about
// `segments` / 10 clips of 10 gait cycles each, spread over 20 motion types (groups under
// locomotion/, idle/, gesture/) with 15 style tags, plausible speeds, strides, cadences,
// turn rates and directions per type. Deterministic for a seed.
Status MakeSyntheticLibrary(Library& library, int segments, uint32_t seed = 1);

}  // namespace motionkb
