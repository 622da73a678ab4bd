#pragma once
// `motionkb bench upload`: what one clip upload costs the service's writer as the library
// grows, printed as JSON (medians). Per library size: the write itself (transaction, skeleton,
// clip with its analysis, the answer's record, commit), the search index reload that
// followed every write until the index became lazy (ClipIndex::Load), and the upload as the
// service now does it (the write, the index marked stale; the next search reloads it once).
// The write alone is the same-run baseline: an upload should cost about that at any size.

#include <string>
#include <vector>

namespace motionkb {

struct BenchUploadArgs {
  std::vector<int> clips{40, 2800};  // library sizes (clips, about ten gait cycles each)
  int repeat = 31;                   // uploads per size; medians are reported
  int frames = 120;                  // frames of each uploaded clip
};

int RunUploadBenchmark(const BenchUploadArgs& args);

}  // namespace motionkb
