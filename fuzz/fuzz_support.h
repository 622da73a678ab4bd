#pragma once
// What the fuzz targets share (fuzz/README.md). A target never reads or writes a file: every
// input it needs besides the fuzzer's bytes is built in memory here.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "motion/skeleton.h"

namespace motionkb::fuzz {

// The fuzzer's bytes as text.
inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// With MOTIONKB_FUZZ_VERBOSE=1 in the environment, prints `what` and the status to stderr: to
// see whether a seed gets past the reader (fuzz/README.md). Returns `status`.
const Status& Report(const char* what, const Status& status);

// data/humanoid.skeleton.json, embedded at build time (fuzz/CMakeLists.txt).
std::string_view HumanoidSkeletonDocument();

// The humanoid skeleton parsed once from that document (the one the sample clips in data/ refer
// to), with library id 1 as if stored. Aborts if the document does not parse: the fuzzers would
// otherwise test nothing.
const Skeleton& HumanoidSkeleton();

// A skeleton whose joints are `names` in order, each the child of the one before (the first is
// the root), offsets 0.1 m up: a stand-in for "the stored skeleton with these joints" when the
// humanoid lacks some. Duplicate or empty names give a skeleton that does not validate, which
// the caller reports as the importer would (no stored skeleton fits).
Skeleton ChainSkeleton(const std::vector<std::string>& names);

}  // namespace motionkb::fuzz
