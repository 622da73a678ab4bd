// BVH text through BvhReader::Parse, the entry `motionkb import` (after reading the file) and
// POST /v1/clips use, with their default options.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_support.h"
#include "importers/bvh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // A new reader per input, so a crash reproduces from its one input (the importer reuses one
  // reader per thread; Parse keeps nothing between calls but buffer capacity).
  motionkb::BvhReader reader;
  auto motion = reader.Parse(motionkb::fuzz::AsText(data, size), "fuzz.bvh");
  motionkb::fuzz::Report("Parse", motion.status());
  // What the importer checks of every clip before storing it.
  if (motion.ok()) motionkb::fuzz::Report("Validate", motion->clip.Validate(motion->skeleton));
  return 0;
}
