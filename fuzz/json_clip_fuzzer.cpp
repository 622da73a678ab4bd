// Clip documents ({"format": "motionkb-clip", ...}) through ParseJsonClip and, for keyframe
// documents, BakeKeyframeClip: what `motionkb import x.json` does after reading the file.
//
// The importer resolves a skeleton reference to a file beside the document or a stored
// skeleton; here every reference resolves to the embedded humanoid skeleton (data/), so keys
// and frames of the sample clips parse, and no reference (/proc/self/mem, ../x) is ever opened.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_support.h"
#include "importers/json_clip.h"
#include "motion/keyframe_clip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace motionkb;
  auto document = ParseJsonClip(
      fuzz::AsText(data, size), "fuzz.json",
      [](const std::string&) -> Result<Skeleton> { return fuzz::HumanoidSkeleton(); });
  fuzz::Report("ParseJsonClip", document.status());
  if (!document.ok()) return 0;
  if (document->clip) {
    fuzz::Report("Validate", document->clip->Validate(document->skeleton));
  } else if (document->keys) {
    auto baked = BakeKeyframeClip(*document->keys, document->skeleton);
    fuzz::Report("BakeKeyframeClip", baked.status());
    if (baked.ok()) fuzz::Report("Validate", baked->Validate(document->skeleton));
  }
  return 0;
}
