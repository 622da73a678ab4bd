#pragma once
// The JSON clip interchange format (docs/json-clip.md, schema docs/json-clip.schema.json): one
// clip per document ("motionkb-clip"), dense frames or keyframes, with an inline skeleton or a
// reference to one; and skeleton documents ("motionkb-skeleton") with joint limits. This file
// reads them; exporters/json_clip_writer.h writes them, with the vocabulary below. This layer
// knows no library: the caller resolves skeleton references (SkeletonResolver).
//
// Errors name the file and the field by its JSON path ("walk.json: keys.joints.LeftLeg.keys[3]
// .t: expected a number, found a string"); a syntax error names the file, line and column.
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "base/status.h"
#include "base/work_limits.h"
#include "motion/clip.h"
#include "motion/keyframe_clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// The vocabulary reader and writer share: the documents' "format" values and the one "version"
// this build reads and writes (every *_deg field converts with base/angles.h's kDegPerRad both
// ways, so that a written angle reads back as the same float).
inline constexpr std::string_view kJsonClipFormat = "motionkb-clip";
inline constexpr std::string_view kJsonSkeletonFormat = "motionkb-skeleton";
inline constexpr int kJsonFormatVersion = 1;

// The skeleton a reference string names ("#12", "humanoid.skeleton.json" beside the clip, a
// stored skeleton's name), or an error saying why not. The api layer provides it.
using SkeletonResolver = std::function<Result<Skeleton>(const std::string& reference)>;

// A parsed clip document: exactly one of `clip` (dense) and `keys` (keyframe form) is set.
// Name, group, tags and description are in whichever is set; ids are 0 unless the resolver
// returned a stored skeleton (then skeleton.id and the clip's skeleton_id are its id).
struct JsonClip {
  Skeleton skeleton;               // inline, or what the resolver returned
  std::string skeleton_reference;  // the reference string; "" for an inline skeleton
  std::optional<Clip> clip;
  std::optional<KeyframeClip> keys;
  std::string source_file;   // the file name without folders ("" for text without a file)
  std::string content_hash;  // ContentHash of the document's bytes
};

// Parses a clip document. `label` names the document in messages (a path or file name);
// `resolver` is called for a skeleton reference; a reference without a resolver is an error.
// The frame rate, the frames the keys make (duration x fps), the keys and the joints are held
// to `limits` before anything is baked.
Result<JsonClip> ParseJsonClip(std::string_view text, const std::string& label,
                               const SkeletonResolver& resolver = nullptr,
                               const WorkLimits& limits = {});
Result<JsonClip> ReadJsonClipFile(const std::string& path,
                                  const SkeletonResolver& resolver = nullptr,
                                  const WorkLimits& limits = {});

// A skeleton document ({"format": "motionkb-skeleton", "version": 1, ...}), limits included.
Result<Skeleton> ParseJsonSkeleton(std::string_view text, const std::string& label);
Result<Skeleton> ReadJsonSkeletonFile(const std::string& path);

// True when the document's "format" field is "motionkb-skeleton" (a cheap sniff, no checks).
bool IsJsonSkeletonDocument(std::string_view text);

}  // namespace motionkb
