#pragma once
// Writes the JSON clip interchange format (docs/json-clip.md, schema docs/json-clip.schema.json)
// that importers/json_clip.h reads: clip documents, dense or keyframes, and skeleton documents.
// Floats are written with the shortest text that reads back as the same float, so that a
// written document reads back bit-identical.

#include <string>

#include "base/status.h"
#include "importers/json_clip.h"
#include "motion/clip.h"
#include "motion/keyframe_clip.h"
#include "motion/skeleton.h"

namespace motionkb {

struct JsonExportOptions {
  // "" writes the skeleton inline; otherwise this reference is written in its place.
  std::string skeleton_reference{};
};

// The dense form of `clip` (frames of `skeleton`).
Status WriteJsonClip(const Skeleton& skeleton, const Clip& clip, const JsonExportOptions& options,
                     std::string& out);
// The keyframe form of `keys` (tracks of `skeleton`'s joints; empty tracks are left out).
Status WriteJsonKeyframeClip(const Skeleton& skeleton, const KeyframeClip& keys,
                             const JsonExportOptions& options, std::string& out);
// A skeleton document.
Status WriteJsonSkeleton(const Skeleton& skeleton, std::string& out);

}  // namespace motionkb
