#pragma once
// The extras motionkb writes into glTF files and reads back (docs/gltf.md, "Extras").
// Private to importers/: it exposes tinygltf types.
//
//   asset.extras.motionkb      {"format_version": 1}
//   node.extras.motionkb       on the root joint: {"skeleton": {"name": s, "unit_scale": x}}
//                              (tinygltf 2.7 writes no skin extras; a skin's are read too);
//                              on any joint: {"limits": {"order": "ZXY", "min_deg": [3],
//                              "max_deg": [3]}}; on the node of end site k: {"end_site": k}
//   animation.extras           {"fps": x, "motionkb": {"name", "group", "tags": {k: v},
//                               "description", "source_file", "content_hash",
//                               "motion_hash", "frame_count", "analysis": {...}}}
// "analysis" holds the clip's gait facts (motion/clip_analysis.h) with angles in *_deg fields and
// unmeasured facts left out; docs/gltf.md lists its members.

#include <tiny_gltf.h>

#include <map>
#include <optional>
#include <span>
#include <string>

#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/skeleton.h"

namespace motionkb::gltf_extras {

constexpr int kFormatVersion = 1;
constexpr const char* kKey = "motionkb";

tinygltf::Value AssetExtras();
// The extras of joint `joint`'s node: its limits, and the skeleton's facts on the root. Null
// when there is nothing to say.
tinygltf::Value JointExtras(const Skeleton& skeleton, int joint);
tinygltf::Value EndSiteExtras(int end_site);
// `analysis` (may be null: none is written) must describe `clip`.
tinygltf::Value AnimationExtras(const Clip& clip, const std::string& motion_hash,
                                const ClipAnalysis* analysis = nullptr);

// What an animation's extras say; fields are unset when absent or of the wrong type.
struct ClipFacts {
  std::optional<double> fps;  // positive and finite
  std::optional<std::string> name, group, description, source_file, content_hash, motion_hash;
  std::optional<std::map<std::string, std::string>> tags;
  std::optional<int64_t> frame_count;
};
ClipFacts ReadAnimationExtras(const tinygltf::Value& extras);
// motionkb.analysis of an animation's extras as a ClipAnalysis (radians, unmeasured facts NaN,
// fps and frame_count from the extras beside it; contact positions are not written, so x and
// z are 0). nullopt when it is absent or has no integer version. A member that is missing or
// of the wrong type reads as unmeasured; a contact or cycle with a missing or wrong member is
// left out.
std::optional<ClipAnalysis> ReadAnimationAnalysis(const tinygltf::Value& extras);

struct SkeletonFacts {
  std::optional<std::string> name;
  std::optional<float> unit_scale;  // positive and finite
};
// From a skin's or a root joint node's extras.
SkeletonFacts ReadSkeletonExtras(const tinygltf::Value& extras);
std::optional<JointLimits> ReadJointLimits(const tinygltf::Value& extras);
std::optional<int> ReadEndSiteIndex(const tinygltf::Value& extras);

// The hash that tells whether an animation's samples changed since motionkb wrote them: XXH3
// 128 over the float32 little-endian bytes of each channel's input then output values, in
// channel order, written like ContentHash ("xxh3-128:" and 32 hex digits). Streams: no copy.
class MotionHasher {
 public:
  MotionHasher();
  ~MotionHasher();
  MotionHasher(const MotionHasher&) = delete;
  MotionHasher& operator=(const MotionHasher&) = delete;
  void Add(std::span<const float> values);
  std::string Finish() const;

 private:
  void* state_;  // XXH3_state_t
};

}  // namespace motionkb::gltf_extras
