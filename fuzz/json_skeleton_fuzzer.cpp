// Skeleton documents ({"format": "motionkb-skeleton", ...}) through ParseJsonSkeleton, as
// `motionkb limits --from` and a clip's skeleton reference read them (after reading the file).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_support.h"
#include "importers/json_clip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text = motionkb::fuzz::AsText(data, size);
  (void)motionkb::IsJsonSkeletonDocument(text);
  auto skeleton = motionkb::ParseJsonSkeleton(text, "fuzz.skeleton.json");
  motionkb::fuzz::Report("ParseJsonSkeleton", skeleton.status());
  if (skeleton.ok()) motionkb::fuzz::Report("Validate", skeleton->Validate());
  return 0;
}
