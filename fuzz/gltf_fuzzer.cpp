// glTF bytes (.glb, or .gltf text with embedded data: buffers) through ParseGltf with no base
// folder, as POST /v1/clips calls it: external buffers are refused, so no file is read.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_support.h"
#include "importers/gltf_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto motions = motionkb::ParseGltf(motionkb::fuzz::AsText(data, size), "fuzz.glb", "");
  motionkb::fuzz::Report("ParseGltf", motions.status());
  if (!motions.ok()) return 0;
  for (const motionkb::Clip& clip : motions->clips) {
    motionkb::fuzz::Report("Validate", clip.Validate(motions->skeleton));
  }
  return 0;
}
