#pragma once
// `motionkb bench import DIR`: BVH import throughput, printed as JSON.

#include <string>

namespace motionkb {

struct BenchImportArgs {
  std::string dir;
  int repeat = 5;  // runs per measurement; the median is reported
};

int RunImportBenchmark(const BenchImportArgs& args);

}  // namespace motionkb
