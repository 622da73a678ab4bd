// The frames BLOB: exact round trips, the documented byte layout, and corrupt input.
#include "db/frame_blob.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::ExpectSameBits;

// A clip of `frames` x `joints` whose floats are all different and include awkward values.
Clip MakeClip(int frames, int joints, bool translations) {
  Clip clip;
  clip.name = "blob-clip";
  clip.joint_count = joints;
  const float awkward[] = {-0.0f,
                           std::numeric_limits<float>::denorm_min(),
                           -std::numeric_limits<float>::denorm_min(),
                           1e-40f,  // another denormal
                           std::numeric_limits<float>::min(),
                           std::numeric_limits<float>::max(),
                           1.0f / 3.0f,
                           -123456.789f};
  int next = 0;
  auto value = [&] {
    const int i = next++;
    return i < 8 ? awkward[i] : 0.001f * static_cast<float>(i) - 0.5f;
  };
  for (int f = 0; f < frames; ++f) {
    clip.root_positions.push_back({value(), value(), value()});
    for (int j = 0; j < joints; ++j) {
      const float x = value(), y = value(), z = value(), w = value();
      clip.rotations.push_back(glm::quat(w, x, y, z));  // glm's constructor takes w first
    }
  }
  if (translations) {
    for (int i = 0; i < frames * joints; ++i)
      clip.translations.push_back({value(), value(), value()});
  }
  return clip;
}

// Little-endian writers, written out byte by byte, for building expected BLOBs by hand.
void AppendU32(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(static_cast<uint8_t>(v & 0xff));
  out.push_back(static_cast<uint8_t>((v >> 8) & 0xff));
  out.push_back(static_cast<uint8_t>((v >> 16) & 0xff));
  out.push_back(static_cast<uint8_t>((v >> 24) & 0xff));
}
void AppendFloat(std::vector<uint8_t>& out, float f) { AppendU32(out, std::bit_cast<uint32_t>(f)); }
void PutU32At(std::vector<uint8_t>& blob, size_t offset, uint32_t v) {
  for (int i = 0; i < 4; ++i) blob[offset + i] = static_cast<uint8_t>(v >> (8 * i));
}

// The layout from the spec: header, root positions, rotations (x, y, z, w), translations.
std::vector<uint8_t> ExpectedBlob(const Clip& clip) {
  std::vector<uint8_t> out = {'M', 'K', 'B', 'F'};
  AppendU32(out, 1);  // version
  AppendU32(out, static_cast<uint32_t>(clip.root_positions.size()));
  AppendU32(out, static_cast<uint32_t>(clip.joint_count));
  AppendU32(out, clip.translations.empty() ? 0u : 1u);
  AppendU32(out, 0);  // reserved
  for (const glm::vec3& p : clip.root_positions) {
    AppendFloat(out, p.x);
    AppendFloat(out, p.y);
    AppendFloat(out, p.z);
  }
  for (const glm::quat& q : clip.rotations) {
    AppendFloat(out, q.x);
    AppendFloat(out, q.y);
    AppendFloat(out, q.z);
    AppendFloat(out, q.w);
  }
  for (const glm::vec3& t : clip.translations) {
    AppendFloat(out, t.x);
    AppendFloat(out, t.y);
    AppendFloat(out, t.z);
  }
  return out;
}

Status Decode(const std::vector<uint8_t>& blob, int joints, Clip* out = nullptr) {
  Clip scratch;
  Clip& clip = out ? *out : scratch;
  clip.name = "walk_017";
  return DecodeFrameBlob(blob, joints, clip);
}

void ExpectCorruption(const std::vector<uint8_t>& blob, int joints, const std::string& what) {
  const Status status = Decode(blob, joints);
  EXPECT_EQ(status.code(), StatusCode::kCorruption) << what << ": " << status.ToString();
  EXPECT_NE(status.message().find("walk_017"), std::string::npos)
      << what << ": the message should name the clip: " << status.message();
}

TEST(FrameBlobTest, SizeByHand) {
  EXPECT_EQ(kFrameBlobHeaderBytes, 24u);
  // 3 frames x 2 joints: 24 + 4 * (3*3 + 3*2*4) = 24 + 4 * 33 = 156.
  EXPECT_EQ(FrameBlobSize(3, 2, false), 156u);
  // ... plus 3*2*3 translation floats = 72 bytes.
  EXPECT_EQ(FrameBlobSize(3, 2, true), 228u);
  EXPECT_EQ(FrameBlobSize(1, 1, false), 24u + 4 * (3 + 4));
  EXPECT_EQ(FrameBlobSize(0, 5, true), 24u);
  // Large counts do not overflow 32 bits: 100000 frames x 60 joints with translations.
  EXPECT_EQ(FrameBlobSize(100000, 60, true), 24u + 4ull * (300000ull + 7ull * 6000000ull));
}

TEST(FrameBlobTest, RoundTripIsBitExactWithoutTranslations) {
  const Clip clip = MakeClip(5, 3, false);
  std::vector<uint8_t> blob;
  EncodeFrameBlob(clip, blob);
  EXPECT_EQ(blob.size(), FrameBlobSize(5, 3, false));
  Clip back;
  back.translations = {{1, 2, 3}};  // stale contents must be replaced
  ASSERT_TRUE(Decode(blob, 3, &back).ok()) << Decode(blob, 3).ToString();
  EXPECT_EQ(back.joint_count, 3);
  ExpectSameBits(back.root_positions, clip.root_positions, "root positions");
  ExpectSameBits(back.rotations, clip.rotations, "rotations");
  EXPECT_TRUE(back.translations.empty());
  // -0.0 kept its sign bit.
  EXPECT_TRUE(std::signbit(back.root_positions[0].x));
  EXPECT_EQ(std::bit_cast<uint32_t>(back.root_positions[0].y), 1u);  // the smallest denormal
}

TEST(FrameBlobTest, RoundTripIsBitExactWithTranslations) {
  const Clip clip = MakeClip(4, 2, true);
  std::vector<uint8_t> blob;
  EncodeFrameBlob(clip, blob);
  EXPECT_EQ(blob.size(), FrameBlobSize(4, 2, true));
  Clip back;
  ASSERT_TRUE(Decode(blob, 2, &back).ok());
  ExpectSameBits(back.root_positions, clip.root_positions, "root positions");
  ExpectSameBits(back.rotations, clip.rotations, "rotations");
  ExpectSameBits(back.translations, clip.translations, "translations");
}

TEST(FrameBlobTest, EncodeClearsTheOutputFirst) {
  const Clip clip = MakeClip(2, 1, false);
  std::vector<uint8_t> blob(1000, 0xAB);
  EncodeFrameBlob(clip, blob);
  EXPECT_EQ(blob, ExpectedBlob(clip));
}

TEST(FrameBlobTest, LayoutMatchesTheSpecByteForByte) {
  for (bool translations : {false, true}) {
    // 258 frames, so that the frame count needs two bytes (0x0102 -> 02 01 00 00).
    const Clip clip = MakeClip(258, 2, translations);
    std::vector<uint8_t> blob;
    EncodeFrameBlob(clip, blob);
    ASSERT_EQ(blob.size(), ExpectedBlob(clip).size());
    EXPECT_EQ(blob, ExpectedBlob(clip)) << "translations " << translations;

    // The header fields spelled out.
    EXPECT_EQ(std::string(blob.begin(), blob.begin() + 4), "MKBF");
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 4, blob.begin() + 8),
              (std::vector<uint8_t>{1, 0, 0, 0}));
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 8, blob.begin() + 12),
              (std::vector<uint8_t>{0x02, 0x01, 0, 0}));
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 12, blob.begin() + 16),
              (std::vector<uint8_t>{2, 0, 0, 0}));
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 16, blob.begin() + 20),
              (std::vector<uint8_t>{translations ? uint8_t{1} : uint8_t{0}, 0, 0, 0}));
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 20, blob.begin() + 24),
              (std::vector<uint8_t>{0, 0, 0, 0}));
    // The first data bytes are root_positions[0].x = -0.0f: 00 00 00 80.
    EXPECT_EQ(std::vector<uint8_t>(blob.begin() + 24, blob.begin() + 28),
              (std::vector<uint8_t>{0, 0, 0, 0x80}));
    // Rotations start after 258 * 12 bytes of positions, x first.
    const size_t rotations_at = 24 + 258 * 12;
    EXPECT_EQ(std::memcmp(blob.data() + rotations_at, &clip.rotations[0].x, 4), 0);
    EXPECT_EQ(std::memcmp(blob.data() + rotations_at + 12, &clip.rotations[0].w, 4), 0);
  }
}

TEST(FrameBlobTest, DecodeReadsMisalignedInput) {
  const Clip clip = MakeClip(3, 2, true);
  std::vector<uint8_t> blob;
  EncodeFrameBlob(clip, blob);
  std::vector<uint8_t> shifted(blob.size() + 1);
  std::memcpy(shifted.data() + 1, blob.data(), blob.size());
  Clip back;
  ASSERT_TRUE(DecodeFrameBlob(std::span(shifted).subspan(1), 2, back).ok());
  ExpectSameBits(back.rotations, clip.rotations, "rotations");
  ExpectSameBits(back.translations, clip.translations, "translations");
}

class CorruptBlobTest : public ::testing::Test {
 protected:
  void SetUp() override { EncodeFrameBlob(MakeClip(3, 2, true), good_); }
  std::vector<uint8_t> good_;
};

TEST_F(CorruptBlobTest, GoodBlobDecodes) { EXPECT_TRUE(Decode(good_, 2).ok()); }

TEST_F(CorruptBlobTest, Short) {
  ExpectCorruption({}, 2, "empty");
  ExpectCorruption({'M', 'K', 'B', 'F'}, 2, "magic only");
  ExpectCorruption(std::vector<uint8_t>(good_.begin(), good_.begin() + 23), 2, "23 bytes");
  ExpectCorruption(std::vector<uint8_t>(good_.begin(), good_.begin() + 24), 2, "header only");
  // Every truncation is an error, never a crash or an over-read.
  for (size_t n = 0; n < good_.size(); ++n) {
    const Status status = Decode(std::vector<uint8_t>(good_.begin(), good_.begin() + n), 2);
    EXPECT_EQ(status.code(), StatusCode::kCorruption) << n << " bytes";
  }
}

TEST_F(CorruptBlobTest, TrailingBytes) {
  std::vector<uint8_t> blob = good_;
  blob.push_back(0);
  ExpectCorruption(blob, 2, "one byte too many");
}

TEST_F(CorruptBlobTest, WrongMagic) {
  std::vector<uint8_t> blob = good_;
  blob[3] = 'G';
  ExpectCorruption(blob, 2, "MKBG");
  blob = good_;
  blob[0] = 'm';
  ExpectCorruption(blob, 2, "mKBF");
}

TEST_F(CorruptBlobTest, WrongVersion) {
  for (uint32_t version : {0u, 2u, 0x01000000u}) {
    std::vector<uint8_t> blob = good_;
    PutU32At(blob, 4, version);
    ExpectCorruption(blob, 2, "version " + std::to_string(version));
  }
}

TEST_F(CorruptBlobTest, JointCountMismatch) {
  ExpectCorruption(good_, 3, "skeleton has 3 joints");
  ExpectCorruption(good_, 1, "skeleton has 1 joint");
  std::vector<uint8_t> blob = good_;
  PutU32At(blob, 12, 3);
  ExpectCorruption(blob, 2, "header says 3 joints");
}

TEST_F(CorruptBlobTest, FrameCountDisagreesWithSize) {
  for (uint32_t frames : {2u, 4u, 0xFFFFFFFFu, 1u << 28, (1u << 28) + 1}) {
    std::vector<uint8_t> blob = good_;
    PutU32At(blob, 8, frames);
    ExpectCorruption(blob, 2, "frames " + std::to_string(frames));
  }
}

TEST_F(CorruptBlobTest, TranslationFlagDisagreesWithSize) {
  std::vector<uint8_t> blob = good_;
  PutU32At(blob, 16, 0);  // says no translations, but the bytes are there
  ExpectCorruption(blob, 2, "flags 0");
}

TEST_F(CorruptBlobTest, UnknownFlags) {
  for (uint32_t flags : {2u, 3u, 0x80000001u}) {
    std::vector<uint8_t> blob = good_;
    PutU32At(blob, 16, flags);
    ExpectCorruption(blob, 2, "flags " + std::to_string(flags));
  }
}

TEST_F(CorruptBlobTest, ZeroFrames) {
  // A header that honestly describes zero frames: 24 bytes, frames 0.
  std::vector<uint8_t> blob(good_.begin(), good_.begin() + 24);
  PutU32At(blob, 8, 0);
  PutU32At(blob, 16, 0);
  ExpectCorruption(blob, 2, "zero frames, no translations");
  PutU32At(blob, 16, 1);
  ExpectCorruption(blob, 2, "zero frames, translations");
}

TEST_F(CorruptBlobTest, RandomHeaderDamageNeverCrashes) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> blob = good_;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i) blob[rng() % 24] ^= static_cast<uint8_t>(1u << (rng() % 8));
    if (blob == good_) continue;
    Clip clip;
    const Status status = Decode(blob, 2, &clip);
    // Only damage confined to the reserved bytes (20..23) may still decode.
    if (status.ok()) {
      EXPECT_EQ(std::memcmp(blob.data(), good_.data(), 20), 0) << "trial " << trial;
      EXPECT_EQ(clip.frame_count(), 3);
    } else {
      EXPECT_EQ(status.code(), StatusCode::kCorruption) << "trial " << trial;
    }
  }
}

}  // namespace
}  // namespace motionkb
