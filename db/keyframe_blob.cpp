#include "db/keyframe_blob.h"

#include <bit>
#include <cstring>
#include <string>

namespace motionkb {
namespace {

constexpr char kMagic[4] = {'M', 'K', 'B', 'K'};
constexpr uint32_t kFlagLoop = 1u;
constexpr uint32_t kFlagClampToLimits = 2u;
constexpr uint32_t kKnownFlags = kFlagLoop | kFlagClampToLimits;
constexpr size_t kRootKeyBytes = 8 + 3 * 4;      // time, x, y, z
constexpr size_t kRotationKeyBytes = 8 + 4 * 4;  // time, x, y, z, w

void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void PutU64(std::vector<uint8_t>& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void PutF32(std::vector<uint8_t>& out, float v) { PutU32(out, std::bit_cast<uint32_t>(v)); }
void PutF64(std::vector<uint8_t>& out, double v) { PutU64(out, std::bit_cast<uint64_t>(v)); }

// Reads little-endian values from a span, remembering when it ran past the end.
class Reader {
 public:
  explicit Reader(std::span<const uint8_t> data) : data_(data) {}
  uint32_t U32() {
    if (!Need(4)) return 0;
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t{data_[pos_ + i]} << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t U64() {
    if (!Need(8)) return 0;
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t{data_[pos_ + i]} << (8 * i);
    pos_ += 8;
    return v;
  }
  float F32() { return std::bit_cast<float>(U32()); }
  double F64() { return std::bit_cast<double>(U64()); }
  size_t remaining() const { return data_.size() - pos_; }
  bool overrun() const { return overrun_; }

 private:
  bool Need(size_t n) {
    if (overrun_ || data_.size() - pos_ < n) {
      overrun_ = true;
      return false;
    }
    return true;
  }
  std::span<const uint8_t> data_;
  size_t pos_ = 0;
  bool overrun_ = false;
};

}  // namespace

void EncodeKeyBlob(const KeyframeClip& keys, std::vector<uint8_t>& out) {
  out.clear();
  size_t total = kKeyBlobHeaderBytes + kRootKeyBytes * keys.root_keys.size();
  for (const auto& track : keys.rotation_keys) total += 4 + kRotationKeyBytes * track.size();
  out.reserve(total);
  for (char c : kMagic) out.push_back(static_cast<uint8_t>(c));
  PutU32(out, kKeyBlobVersion);
  PutU32(out, static_cast<uint32_t>(keys.rotation_keys.size()));
  PutU32(out, (keys.loop ? kFlagLoop : 0u) | (keys.clamp_to_limits ? kFlagClampToLimits : 0u));
  PutF64(out, keys.fps);
  PutF64(out, keys.duration);
  PutU32(out, static_cast<uint32_t>(keys.root_keys.size()));
  for (const PositionKey& key : keys.root_keys) {
    PutF64(out, key.time);
    for (int k = 0; k < 3; ++k) PutF32(out, key.position[k]);
  }
  for (const auto& track : keys.rotation_keys) {
    PutU32(out, static_cast<uint32_t>(track.size()));
    for (const RotationKey& key : track) {
      PutF64(out, key.time);
      PutF32(out, key.rotation.x);
      PutF32(out, key.rotation.y);
      PutF32(out, key.rotation.z);
      PutF32(out, key.rotation.w);
    }
  }
}

Status DecodeKeyBlob(std::span<const uint8_t> blob, int joint_count, KeyframeClip& keys) {
  if (blob.size() < kKeyBlobHeaderBytes || std::memcmp(blob.data(), kMagic, 4) != 0) {
    return Status::Corruption("keys BLOB has no MKBK header (" + std::to_string(blob.size()) +
                              " bytes)");
  }
  Reader in(blob.subspan(4));
  const uint32_t version = in.U32();
  if (version != kKeyBlobVersion) {
    return Status::Corruption("keys BLOB has layout version " + std::to_string(version) +
                              "; this build reads version " + std::to_string(kKeyBlobVersion));
  }
  const uint32_t joints = in.U32();
  if (joints != static_cast<uint32_t>(joint_count)) {
    return Status::Corruption("keys BLOB holds " + std::to_string(joints) +
                              " joint tracks; the clip has " + std::to_string(joint_count) +
                              " joints");
  }
  const uint32_t flags = in.U32();
  if ((flags & ~kKnownFlags) != 0) {
    return Status::Corruption("keys BLOB has unknown flags " + std::to_string(flags));
  }
  keys.loop = (flags & kFlagLoop) != 0;
  keys.clamp_to_limits = (flags & kFlagClampToLimits) != 0;
  keys.fps = in.F64();
  keys.duration = in.F64();
  const uint32_t root_count = in.U32();
  if (root_count > in.remaining() / kRootKeyBytes) {
    return Status::Corruption("keys BLOB: " + std::to_string(root_count) +
                              " root keys do not fit in it");
  }
  keys.root_keys.resize(root_count);
  for (PositionKey& key : keys.root_keys) {
    key.time = in.F64();
    for (int k = 0; k < 3; ++k) key.position[k] = in.F32();
  }
  keys.rotation_keys.assign(joints, {});
  for (uint32_t j = 0; j < joints; ++j) {
    const uint32_t count = in.U32();
    if (in.overrun() || count > in.remaining() / kRotationKeyBytes) {
      return Status::Corruption("keys BLOB: joint " + std::to_string(j) + "'s " +
                                std::to_string(count) + " keys do not fit in it");
    }
    auto& track = keys.rotation_keys[j];
    track.resize(count);
    for (RotationKey& key : track) {
      key.time = in.F64();
      key.rotation.x = in.F32();
      key.rotation.y = in.F32();
      key.rotation.z = in.F32();
      key.rotation.w = in.F32();
    }
  }
  if (in.overrun() || in.remaining() != 0) {
    return Status::Corruption(
        "keys BLOB is " + std::to_string(blob.size()) + " bytes; its counts need " +
        std::to_string(blob.size() - in.remaining()) + (in.overrun() ? " or more" : ""));
  }
  return Status::Ok();
}

}  // namespace motionkb
