#include "db/frame_blob.h"

#include <bit>
#include <cstring>

namespace motionkb {
namespace {

static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 must be three packed floats");
static_assert(sizeof(glm::quat) == 4 * sizeof(float), "glm::quat must be four packed floats");

constexpr char kMagic[4] = {'M', 'K', 'B', 'F'};
constexpr uint32_t kFlagTranslations = 1u;

void PutU32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint32_t GetU32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

// Copies `count` floats between host order and little-endian bytes.
void FloatsToLittleEndian(const float* src, size_t count, uint8_t* dst) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(dst, src, count * sizeof(float));
  } else {
    for (size_t i = 0; i < count; ++i) PutU32(dst + 4 * i, std::bit_cast<uint32_t>(src[i]));
  }
}

void FloatsFromLittleEndian(const uint8_t* src, size_t count, float* dst) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(dst, src, count * sizeof(float));
  } else {
    for (size_t i = 0; i < count; ++i) dst[i] = std::bit_cast<float>(GetU32(src + 4 * i));
  }
}

// The float array behind a vector of glm vectors or quaternions (tightly packed, see above).
template <class T>
float* Floats(std::vector<T>& v) {
  return reinterpret_cast<float*>(v.data());
}
template <class T>
const float* Floats(const std::vector<T>& v) {
  return reinterpret_cast<const float*>(v.data());
}

}  // namespace

size_t FrameBlobSize(int frame_count, int joint_count, bool has_translations) {
  const size_t frames = static_cast<size_t>(frame_count);
  const size_t joint_frames = frames * static_cast<size_t>(joint_count);
  return kFrameBlobHeaderBytes + sizeof(float) * (3 * frames + 4 * joint_frames +
                                                  (has_translations ? 3 * joint_frames : 0));
}

void EncodeFrameBlob(const Clip& clip, std::vector<uint8_t>& out) {
  const size_t frames = clip.root_positions.size();
  out.assign(FrameBlobSize(static_cast<int>(frames), clip.joint_count, clip.has_translations()), 0);
  uint8_t* p = out.data();
  std::memcpy(p, kMagic, 4);
  PutU32(p + 4, kFrameBlobVersion);
  PutU32(p + 8, static_cast<uint32_t>(frames));
  PutU32(p + 12, static_cast<uint32_t>(clip.joint_count));
  PutU32(p + 16, clip.has_translations() ? kFlagTranslations : 0u);
  PutU32(p + 20, 0u);
  p += kFrameBlobHeaderBytes;
  FloatsToLittleEndian(Floats(clip.root_positions), 3 * frames, p);
  p += 3 * frames * sizeof(float);
  FloatsToLittleEndian(Floats(clip.rotations), 4 * clip.rotations.size(), p);
  p += 4 * clip.rotations.size() * sizeof(float);
  if (clip.has_translations()) {
    FloatsToLittleEndian(Floats(clip.translations), 3 * clip.translations.size(), p);
  }
}

Status DecodeFrameBlob(std::span<const uint8_t> blob, int joint_count, Clip& clip) {
  if (blob.size() < kFrameBlobHeaderBytes || std::memcmp(blob.data(), kMagic, 4) != 0) {
    return Status::Corruption("frames of clip '" + clip.name + "' do not start with 'MKBF'");
  }
  const uint32_t version = GetU32(blob.data() + 4);
  if (version != kFrameBlobVersion) {
    return Status::Corruption("frames of clip '" + clip.name + "' have layout version " +
                              std::to_string(version) + "; this build reads version " +
                              std::to_string(kFrameBlobVersion));
  }
  const uint32_t frames = GetU32(blob.data() + 8);
  const uint32_t joints = GetU32(blob.data() + 12);
  const uint32_t flags = GetU32(blob.data() + 16);
  if (joints != static_cast<uint32_t>(joint_count)) {
    return Status::Corruption("frames of clip '" + clip.name + "' hold " + std::to_string(joints) +
                              " joints; the skeleton has " + std::to_string(joint_count));
  }
  if ((flags & ~kFlagTranslations) != 0) {
    return Status::Corruption("frames of clip '" + clip.name + "' have unknown flags");
  }
  const bool has_translations = (flags & kFlagTranslations) != 0;
  if (frames == 0 || frames > (1u << 28) ||
      blob.size() != FrameBlobSize(static_cast<int>(frames), joint_count, has_translations)) {
    return Status::Corruption(
        "frames of clip '" + clip.name + "' are " + std::to_string(blob.size()) +
        " bytes; the header implies " +
        std::to_string(FrameBlobSize(static_cast<int>(frames), joint_count, has_translations)));
  }
  const size_t joint_frames = static_cast<size_t>(frames) * joints;
  clip.joint_count = joint_count;
  clip.root_positions.resize(frames);
  clip.rotations.resize(joint_frames);
  clip.translations.resize(has_translations ? joint_frames : 0);
  const uint8_t* p = blob.data() + kFrameBlobHeaderBytes;
  FloatsFromLittleEndian(p, 3 * static_cast<size_t>(frames), Floats(clip.root_positions));
  p += 3 * static_cast<size_t>(frames) * sizeof(float);
  FloatsFromLittleEndian(p, 4 * joint_frames, Floats(clip.rotations));
  p += 4 * joint_frames * sizeof(float);
  if (has_translations) FloatsFromLittleEndian(p, 3 * joint_frames, Floats(clip.translations));
  return Status::Ok();
}

}  // namespace motionkb
