#pragma once
// The frames BLOB: a clip's per-frame root positions, rotations and translations as
// little-endian float32 with a small versioned header. Specified in docs/frame-blob.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "base/status.h"
#include "motion/clip.h"

namespace motionkb {

inline constexpr uint32_t kFrameBlobVersion = 1;
inline constexpr size_t kFrameBlobHeaderBytes = 24;

// Appends the clip's frames to `out` (cleared first). The clip must be valid.
void EncodeFrameBlob(const Clip& clip, std::vector<uint8_t>& out);

// Fills the clip's root_positions, rotations and translations from `blob`; checks that the
// header's counts match `joint_count` and the BLOB's size. Errors are kCorruption.
Status DecodeFrameBlob(std::span<const uint8_t> blob, int joint_count, Clip& clip);

// Size in bytes of the BLOB for these counts.
size_t FrameBlobSize(int frame_count, int joint_count, bool has_translations);

}  // namespace motionkb
