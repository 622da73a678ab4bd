#pragma once
// The keys BLOB: a keyframe clip's authored keys (root positions, per-joint rotations) with
// the timing fields, little-endian with a small versioned header. Specified in
// docs/library-format.md ("Keyframe clips"). Names, groups, tags and descriptions are not in
// it: they live in the clip's row.

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "motion/keyframe_clip.h"

namespace motionkb {

inline constexpr uint32_t kKeyBlobVersion = 1;
inline constexpr size_t kKeyBlobHeaderBytes = 36;

// Writes the keys of `keys` to `out` (cleared first): fps, duration, loop, clamp_to_limits, root
// keys and every joint's rotation keys, times as float64 and values as float32 so that keys read
// back exactly.
void EncodeKeyBlob(const KeyframeClip& keys, std::vector<uint8_t>& out);

// Fills fps, duration, loop, clamp_to_limits, root_keys and rotation_keys of `keys` from `blob`;
// the joint count must be `joint_count`, every count must fit the BLOB's size exactly. Errors are
// kCorruption.
Status DecodeKeyBlob(std::span<const uint8_t> blob, int joint_count, KeyframeClip& keys);

}  // namespace motionkb
