// BVH import: hierarchy and channel rules, rotation semantics, units and axes, and the exact
// messages for malformed files. Every BVH text is written here, so each expectation is
// computed by hand (or with glm directly), never copied from the reader's output.

#include "importers/bvh_reader.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <initializer_list>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "motion/forward_kinematics.h"
#include "tests/support/test_support.h"

// ---- allocation probe: the largest single allocation since the last reset. It lets a test
// prove that an absurd "Frames:" count is rejected before any frame storage is allocated.
namespace {
std::atomic<size_t> g_largest_allocation{0};
}  // namespace

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // new is malloc here, so free matches
void* operator new(std::size_t size) {
  size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace motionkb {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kEps = 1e-5f;

float Rad(float degrees) { return degrees * kPi / 180.0f; }

// A rotation of `degrees` about axis 'X', 'Y' or 'Z', built with glm independently of the reader.
glm::quat AxisRotation(char axis, float degrees) {
  const glm::vec3 v(axis == 'X' ? 1.0f : 0.0f, axis == 'Y' ? 1.0f : 0.0f,
                    axis == 'Z' ? 1.0f : 0.0f);
  return glm::angleAxis(Rad(degrees), v);
}

// The angle in radians between two rotations (q and -q are the same rotation).
// Computed in double as 2 atan2(|v|, |w|) of a^-1 b, which stays exact near zero (acos of a
// float dot product cannot resolve angles below ~7e-4 rad).
float RotationAngle(const glm::quat& a, const glm::quat& b) {
  const glm::dquat d =
      glm::conjugate(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
  return static_cast<float>(2.0 *
                            std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w)));
}

::testing::AssertionResult Near(const glm::vec3& actual, const glm::vec3& expected,
                                float tolerance = kEps) {
  if (glm::length(actual - expected) <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "(" << actual.x << ", " << actual.y << ", " << actual.z << ") is not within "
         << tolerance << " of (" << expected.x << ", " << expected.y << ", " << expected.z << ")";
}

::testing::AssertionResult SameRotation(const glm::quat& actual, const glm::quat& expected,
                                        float tolerance = 1e-5f) {
  const float angle = RotationAngle(actual, expected);
  if (angle <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "rotations differ by " << angle << " rad";
}

// 1-based line of the `occurrence`-th appearance of `needle` in `text`, counted by hand.
int LineOf(std::string_view text, std::string_view needle, int occurrence = 1) {
  size_t at = std::string_view::npos;
  size_t from = 0;
  for (int i = 0; i < occurrence; ++i) {
    at = text.find(needle, from);
    if (at == std::string_view::npos) return -1;
    from = at + 1;
  }
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

// `text` with the first `from` replaced by `to`.
std::string ReplaceOnce(std::string_view text, std::string_view from, std::string_view to) {
  std::string out(text);
  const size_t at = out.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the text";
  if (at != std::string::npos) out.replace(at, from.size(), to);
  return out;
}

// `text` with every '\n' written as "\r\n".
std::string Crlf(std::string_view text) {
  std::string out;
  for (char c : text) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
  return out;
}

BvhImportOptions Scale(float metres_per_unit) {
  BvhImportOptions options;
  options.scale = metres_per_unit;
  return options;
}

Result<ImportedMotion> Parse(std::string_view text, const BvhImportOptions& options = Scale(1.0f)) {
  BvhReader reader;
  return reader.Parse(text, "walk.bvh", options);
}

// Parses `text` and expects an InvalidArgument whose message starts "walk.bvh:LINE: " and
// contains every one of `parts`.
::testing::AssertionResult FailsAt(std::string_view text, int line,
                                   std::initializer_list<std::string_view> parts,
                                   const BvhImportOptions& options = Scale(1.0f)) {
  auto result = Parse(text, options);
  if (result.ok()) return ::testing::AssertionFailure() << "parse succeeded";
  const std::string& message = result.status().message();
  if (result.status().code() != StatusCode::kInvalidArgument) {
    return ::testing::AssertionFailure()
           << "code " << StatusCodeName(result.status().code()) << ": " << message;
  }
  const std::string prefix = "walk.bvh:" + std::to_string(line) + ": ";
  if (message.rfind(prefix, 0) != 0) {
    return ::testing::AssertionFailure()
           << "'" << message << "' does not start with '" << prefix << "'";
  }
  for (std::string_view part : parts) {
    if (message.find(part) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "'" << message << "' does not contain '" << part << "'";
    }
  }
  return ::testing::AssertionSuccess() << message;
}

// Field-by-field, bit-exact equality of two imports.
void ExpectSameMotion(const ImportedMotion& a, const ImportedMotion& b) {
  ASSERT_EQ(a.skeleton.joint_count(), b.skeleton.joint_count());
  for (int j = 0; j < a.skeleton.joint_count(); ++j) {
    EXPECT_EQ(a.skeleton.joints[j].name, b.skeleton.joints[j].name);
    EXPECT_EQ(a.skeleton.joints[j].parent, b.skeleton.joints[j].parent);
    EXPECT_EQ(a.skeleton.joints[j].offset, b.skeleton.joints[j].offset) << "joint " << j;
  }
  ASSERT_EQ(a.skeleton.end_sites.size(), b.skeleton.end_sites.size());
  for (size_t s = 0; s < a.skeleton.end_sites.size(); ++s) {
    EXPECT_EQ(a.skeleton.end_sites[s].parent, b.skeleton.end_sites[s].parent);
    EXPECT_EQ(a.skeleton.end_sites[s].offset, b.skeleton.end_sites[s].offset);
  }
  EXPECT_EQ(a.skeleton.unit_scale, b.skeleton.unit_scale);
  EXPECT_EQ(a.scale_detected, b.scale_detected);
  EXPECT_EQ(a.clip.fps, b.clip.fps);
  EXPECT_EQ(a.clip.joint_count, b.clip.joint_count);
  EXPECT_EQ(a.clip.root_positions, b.clip.root_positions);
  EXPECT_EQ(a.clip.translations, b.clip.translations);
  ASSERT_EQ(a.clip.rotations.size(), b.clip.rotations.size());
  for (size_t i = 0; i < a.clip.rotations.size(); ++i) {
    EXPECT_EQ(a.clip.rotations[i], b.clip.rotations[i]) << "rotation " << i;
  }
}

glm::quat Rotation(const ImportedMotion& m, int frame, int joint) {
  return m.clip.rotations[static_cast<size_t>(frame) * m.clip.joint_count + joint];
}

std::vector<JointTransform> WorldPose(const ImportedMotion& m, int frame) {
  std::vector<JointTransform> world(m.skeleton.joint_count());
  Status status = ComputeWorldPose(m.skeleton, m.clip, frame, world);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return world;
}

// Five joints: a 6-channel root, a spine chain ending in an End Site, a leg with an End Site.
// 6 + 3 + 3 + 3 = 15 values per frame.
constexpr std::string_view kSmallBvh =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT Head\n"
    "    {\n"
    "      OFFSET 0 20 0\n"
    "      CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 5 0\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  JOINT LeftLeg\n"
    "  {\n"
    "    OFFSET 8 -4 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -40 2\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "10 20 30 0 0 0 0 0 0 0 0 0 0 0 0\n"
    "11 21 31 90 0 0 0 45 0 0 0 -30 10 20 30\n";

// A two-joint file with `channels` on the root, a 3-rotation child, and `frame` as its only frame.
std::string RootChannelsBvh(std::string_view channels, std::string_view frame) {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS " + std::string(channels) +
         "\n  JOINT Spine\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    End Site\n    {\n      OFFSET 0 1 0\n    }\n  }\n}\nMOTION\nFrames: 1\n"
         "Frame Time: 0.04\n" +
         std::string(frame) + "\n";
}

// A small humanoid of 17 joints, about 1.7 m tall, written in a unit of 1/units_per_cm cm:
// 1 writes centimetres, 0.01 metres, 10 millimetres. Its root stands at (5, 90, -20) cm.
// 6 + 16 * 3 = 54 values per frame.
std::string HumanBvh(double units_per_cm) {
  auto num = [&](double cm) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", cm * units_per_cm);
    return std::string(buffer);
  };
  auto offset = [&](double x, double y, double z) {
    return "OFFSET " + num(x) + " " + num(y) + " " + num(z) + "\n";
  };
  const std::string rot = "CHANNELS 3 Zrotation Xrotation Yrotation\n";
  auto end_site = [&](double x, double y, double z) {
    return "End Site\n{\n" + offset(x, y, z) + "}\n";
  };
  auto limb = [&](const std::string& side, double sx, const char* a, const char* b, const char* c,
                  bool arm) {
    std::string s;
    if (arm) {
      s += "JOINT " + side + a + "\n{\n" + offset(15 * sx, 15, 0) + rot;
      s += "JOINT " + side + b + "\n{\n" + offset(28 * sx, 0, 0) + rot;
      s += "JOINT " + side + c + "\n{\n" + offset(25 * sx, 0, 0) + rot + end_site(18 * sx, 0, 0);
    } else {
      s += "JOINT " + side + a + "\n{\n" + offset(10 * sx, -5, 0) + rot;
      s += "JOINT " + side + b + "\n{\n" + offset(0, -45, 0) + rot;
      s += "JOINT " + side + c + "\n{\n" + offset(0, -42, 0) + rot + end_site(0, -5, 12);
    }
    return s + "}\n}\n}\n";
  };
  std::string text = "HIERARCHY\nROOT Hips\n{\n" + offset(0, 90, 0) +
                     "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  text += limb("Left", 1, "UpLeg", "Leg", "Foot", false);
  text += limb("Right", -1, "UpLeg", "Leg", "Foot", false);
  text += "JOINT Spine\n{\n" + offset(0, 10, 0) + rot;
  text += "JOINT Chest\n{\n" + offset(0, 25, 0) + rot;
  text += "JOINT Neck\n{\n" + offset(0, 20, 0) + rot;
  text += "JOINT Head\n{\n" + offset(0, 10, 0) + rot + end_site(0, 15, 0) + "}\n}\n";
  text += limb("Left", 1, "Arm", "ForeArm", "Hand", true);
  text += limb("Right", -1, "Arm", "ForeArm", "Hand", true);
  text += "}\n}\n}\n";  // Chest, Spine, Hips
  text += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n";
  text += num(5) + " " + num(90) + " " + num(-20);
  for (int v = 3; v < 54; ++v) text += " 0";
  return text + "\n";
}

// ------------------------------------------------------------------ structure

TEST(BvhReaderTest, ParsesJointsOffsetsEndSitesAndFrames) {
  auto m = Parse(kSmallBvh);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  const Skeleton& s = m->skeleton;
  ASSERT_EQ(s.joint_count(), 4);
  EXPECT_EQ(s.joints[0].name, "Hips");
  EXPECT_EQ(s.joints[1].name, "Spine");
  EXPECT_EQ(s.joints[2].name, "Head");
  EXPECT_EQ(s.joints[3].name, "LeftLeg");
  EXPECT_EQ(s.joints[0].parent, -1);
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_EQ(s.joints[2].parent, 1);
  EXPECT_EQ(s.joints[3].parent, 0);
  EXPECT_TRUE(Near(s.joints[0].offset, {1, 2, 3}));
  EXPECT_TRUE(Near(s.joints[3].offset, {8, -4, 0}));
  ASSERT_EQ(s.end_sites.size(), 2u);
  EXPECT_EQ(s.end_sites[0].parent, 2);
  EXPECT_TRUE(Near(s.end_sites[0].offset, {0, 5, 0}));
  EXPECT_EQ(s.end_sites[1].parent, 3);
  EXPECT_TRUE(Near(s.end_sites[1].offset, {0, -40, 2}));

  const Clip& c = m->clip;
  EXPECT_EQ(c.frame_count(), 2);
  EXPECT_EQ(c.joint_count, 4);
  EXPECT_EQ(c.fps, 30.0);
  EXPECT_FALSE(c.has_translations());  // only the root has position channels
  EXPECT_TRUE(Near(c.root_positions[0], {10, 20, 30}));
  EXPECT_TRUE(Near(c.root_positions[1], {11, 21, 31}));
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 0), AxisRotation('Z', 90)));
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 1), AxisRotation('X', 45)));
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 2), AxisRotation('Y', -30)));
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 3),
                           AxisRotation('Z', 10) * AxisRotation('X', 20) * AxisRotation('Y', 30)));
  EXPECT_TRUE(s.Validate().ok());
  EXPECT_TRUE(c.Validate(s).ok());
}

TEST(BvhReaderTest, RotationChannelsMultiplyInListedOrderForEveryOrder) {
  const char* orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  const float angles[3] = {30.0f, -45.0f, 60.0f};
  for (const char* order : orders) {
    SCOPED_TRACE(order);
    std::string channels = "3";
    for (int i = 0; i < 3; ++i) channels += std::string(" ") + order[i] + "rotation";
    auto m = Parse(RootChannelsBvh(channels, "30 -45 60 0 0 0"));
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    const glm::quat expected = AxisRotation(order[0], angles[0]) *
                               AxisRotation(order[1], angles[1]) *
                               AxisRotation(order[2], angles[2]);
    EXPECT_TRUE(SameRotation(Rotation(*m, 0, 0), expected));
    // The reverse product is a different rotation, so the check above can tell orders apart.
    const glm::quat reversed = AxisRotation(order[2], angles[2]) *
                               AxisRotation(order[1], angles[1]) *
                               AxisRotation(order[0], angles[0]);
    EXPECT_GT(RotationAngle(Rotation(*m, 0, 0), reversed), 0.1f);
  }
}

TEST(BvhReaderTest, PositionAndRotationChannelsMayInterleaveInAnyOrder) {
  auto m = Parse(RootChannelsBvh("6 Yrotation Xposition Zrotation Yposition Xrotation Zposition",
                                 "10 1 20 2 30 3 0 0 0"));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_TRUE(Near(m->clip.root_positions[0], {1, 2, 3}));
  EXPECT_TRUE(SameRotation(Rotation(*m, 0, 0),
                           AxisRotation('Y', 10) * AxisRotation('Z', 20) * AxisRotation('X', 30)));
}

TEST(BvhReaderTest, RotationOnlyRootSitsAtItsOffset) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 4 90 -6\n  CHANNELS 3 Yrotation Xrotation Zrotation\n"
      "  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n"
      "0 0 0\n90 0 0\n";
  auto m = Parse(text, Scale(0.01f));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->clip.frame_count(), 2);
  EXPECT_TRUE(Near(m->clip.root_positions[0], {0.04f, 0.90f, -0.06f}));
  EXPECT_TRUE(Near(m->clip.root_positions[1], {0.04f, 0.90f, -0.06f}));
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 0), AxisRotation('Y', 90)));
  EXPECT_EQ(m->clip.fps, 100.0);
}

TEST(BvhReaderTest, PositionChannelsReplaceTheOffsetInsteadOfAddingToIt) {
  // LeftArm: OFFSET 10 5 0 with only an Xposition channel: x comes from the channel (3), y and
  // z stay the OFFSET's (5, 0). In centimetres, so metres are 1/100 of that.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  JOINT LeftArm\n  {\n    OFFSET 10 5 0\n    CHANNELS 4 Xposition Zrotation Xrotation "
      "Yrotation\n    End Site\n    {\n      OFFSET 10 0 0\n    }\n  }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 3 0 0 0\n";
  auto m = Parse(text, Scale(0.01f));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_TRUE(m->clip.has_translations());
  EXPECT_TRUE(Near(m->clip.LocalTranslation(m->skeleton, 0, 1), {0.03f, 0.05f, 0.0f}));
  EXPECT_TRUE(Near(m->clip.root_positions[0], {0, 0, 0}));
  const auto world = WorldPose(*m, 0);
  EXPECT_TRUE(Near(world[1].position, {0.03f, 0.05f, 0.0f}));  // not 0.13
}

TEST(BvhReaderTest, SixChannelsOnNonRootJointsAnimateTheirTranslation) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 6 "
      "Xposition Yposition Zposition Zrotation Xrotation Yrotation\n    JOINT Head\n    {\n"
      "      OFFSET 0 20 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 5 0\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "1 2 3 0 0 0 4 5 6 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 -1 12 7 0 0 90 0 0 0\n";
  auto m = Parse(text);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_TRUE(m->clip.has_translations());
  ASSERT_EQ(m->clip.translations.size(), 2u * 3u);
  EXPECT_TRUE(Near(m->clip.translations[0 * 3 + 0], {0, 0, 0}));  // root slot unused
  EXPECT_TRUE(Near(m->clip.translations[0 * 3 + 1], {4, 5, 6}));
  EXPECT_TRUE(Near(m->clip.translations[0 * 3 + 2], {0, 20, 0}));  // Head: its OFFSET
  EXPECT_TRUE(Near(m->clip.translations[1 * 3 + 1], {-1, 12, 7}));
  EXPECT_TRUE(Near(m->clip.root_positions[0], {1, 2, 3}));
  // Frame 1: Spine at (-1, 12, 7), turned 90 degrees about Y, so Head's (0, 20, 0) stays up.
  const auto world = WorldPose(*m, 1);
  EXPECT_TRUE(Near(world[1].position, {-1, 12, 7}));
  EXPECT_TRUE(Near(world[2].position, {-1, 32, 7}));
}

TEST(BvhReaderTest, JointWithZeroChannelsKeepsItsRestPose) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  JOINT Neck\n  {\n    OFFSET 0 2 0\n    CHANNELS 0\n    JOINT Head\n    {\n"
      "      OFFSET 0 1 0\n      CHANNELS 1 Xrotation\n      End Site\n      {\n"
      "        OFFSET 0 0 1\n      }\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n"
      "0 0 90 90\n";
  auto m = Parse(text);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->skeleton.joint_count(), 3);
  EXPECT_TRUE(SameRotation(Rotation(*m, 0, 1), glm::quat(1, 0, 0, 0)));
  EXPECT_TRUE(SameRotation(Rotation(*m, 0, 2), AxisRotation('X', 90)));
  // Hips turned 90 about Y: Neck's (0, 2, 0) and Head's (0, 1, 0) are unchanged by it.
  const auto world = WorldPose(*m, 0);
  EXPECT_TRUE(Near(world[1].position, {0, 2, 0}));
  EXPECT_TRUE(Near(world[2].position, {0, 3, 0}));
}

TEST(BvhReaderTest, WorldPositionsMatchHandComputedChainOfMixedOrders) {
  // Hips ZXY (0, 0, 90) = Ry(90); Spine XYZ (90, 90, 0) = Rx(90) Ry(90); Head YZX;
  // Nose has no channels. All offsets are in metres.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 2 3 4\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n"
      "    JOINT Head\n    {\n      OFFSET 1 0 0\n      CHANNELS 3 Yrotation Zrotation Xrotation\n"
      "      JOINT Nose\n      {\n        OFFSET 0 0 1\n        CHANNELS 0\n"
      "        End Site\n        {\n          OFFSET 0 0 1\n        }\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "0 0 90 90 90 0 0 0 0\n"
      "0 0 90 90 90 0 90 0 0\n";
  auto m = Parse(text);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  // Ry(90): x -> -z, z -> x. Rx(90): -z -> y. So Spine's world rotation Ry Rx Ry maps
  // x -> (0, 1, 0) and z -> (0, 0, -1).
  auto f0 = WorldPose(*m, 0);
  EXPECT_TRUE(Near(f0[0].position, {2, 3, 4}));
  EXPECT_TRUE(Near(f0[1].position, {2, 3, 3}));
  EXPECT_TRUE(Near(f0[2].position, {2, 4, 3}));
  EXPECT_TRUE(Near(f0[3].position, {2, 4, 2}));
  // Frame 1 turns Head by Ry(90): Nose's z -> x -> (0, 1, 0).
  auto f1 = WorldPose(*m, 1);
  EXPECT_TRUE(Near(f1[2].position, {2, 4, 3}));
  EXPECT_TRUE(Near(f1[3].position, {2, 5, 3}));
}

// ------------------------------------------------------------------ lexical freedom

TEST(BvhReaderTest, AcceptsCrlfTabsAndOddWhitespace) {
  auto plain = Parse(kSmallBvh);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();

  auto from_crlf = Parse(Crlf(kSmallBvh));
  ASSERT_TRUE(from_crlf.ok()) << from_crlf.status().ToString();
  ExpectSameMotion(*plain, *from_crlf);
  EXPECT_EQ(from_crlf->skeleton.joints[1].name, "Spine");  // no trailing '\r'

  std::string odd;  // every run of spaces becomes tabs and spaces; lines get trailing blanks
  for (char c : kSmallBvh) {
    if (c == ' ') {
      odd += " \t ";
    } else if (c == '\n') {
      odd += " \t\r\n";
    } else {
      odd += c;
    }
  }
  auto from_odd = Parse(odd);
  ASSERT_TRUE(from_odd.ok()) << from_odd.status().ToString();
  ExpectSameMotion(*plain, *from_odd);
  EXPECT_EQ(from_odd->skeleton.joints[3].name, "LeftLeg");
}

TEST(BvhReaderTest, ParsesExponentsAndPlusSigns) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET +1.5E+01 -2e-1 +0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n    OFFSET 0 1E1 0\n  }\n}\nMOTION\nFrames: +1\n"
      "Frame Time: 3.33333e-2\n"
      "1e-3 2.5E+01 +3 +9e1 -4.5e1 0.0E0\n";
  auto m = Parse(text);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_TRUE(Near(m->skeleton.joints[0].offset, {15, -0.2f, 0}));
  EXPECT_TRUE(Near(m->skeleton.end_sites[0].offset, {0, 10, 0}));
  EXPECT_TRUE(Near(m->clip.root_positions[0], {0.001f, 25, 3}));
  EXPECT_TRUE(SameRotation(Rotation(*m, 0, 0), AxisRotation('Z', 90) * AxisRotation('X', -45)));
  EXPECT_EQ(m->clip.fps, 30.0);
}

TEST(BvhReaderTest, FrameTimeSnapsToWholeFramesPerSecond) {
  struct Case {
    const char* frame_time;
    double fps;
  };
  const Case cases[] = {{"0.0333333", 30.0},  {"0.033333", 30.0},  {"0.01", 100.0},
                        {"0.04166667", 24.0}, {"0.0416667", 24.0}, {"0.00833333", 120.0},
                        {"0.016667", 60.0},   {"0.04", 25.0}};
  const std::string base = RootChannelsBvh("3 Zrotation Xrotation Yrotation", "0 0 0 0 0 0");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.frame_time);
    auto m =
        Parse(ReplaceOnce(base, "Frame Time: 0.04", std::string("Frame Time: ") + c.frame_time));
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    EXPECT_EQ(m->clip.fps, c.fps);
  }
  // A rate that is not close to a whole number is kept as it is.
  auto odd = Parse(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.03\n0\n");
  ASSERT_TRUE(odd.ok()) << odd.status().ToString();
  EXPECT_NEAR(odd->clip.fps, 100.0 / 3.0, 1e-9);
}

TEST(BvhReaderTest, SkipsBlankLinesBetweenFramesAndAtTheEnd) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "}\nMOTION\nFrames: 3\nFrame Time: 0.0333333\n"
      "\n1 0 0\n\n   \t\n2 0 0\r\n\r\n3 0 0\n\n\n  \n";
  auto m = Parse(text);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->clip.frame_count(), 3);
  EXPECT_TRUE(Near(m->clip.root_positions[0], {1, 0, 0}));
  EXPECT_TRUE(Near(m->clip.root_positions[1], {2, 0, 0}));
  EXPECT_TRUE(Near(m->clip.root_positions[2], {3, 0, 0}));
  // The last frame line may also end without a newline.
  auto no_newline = Parse(text.substr(0, text.find("3 0 0") + 5));
  ASSERT_TRUE(no_newline.ok()) << no_newline.status().ToString();
  EXPECT_EQ(no_newline->clip.frame_count(), 3);
}

// ------------------------------------------------------------------ units and axes

TEST(BvhReaderTest, DetectsUnitScaleOfAHumanInCentimetresMetresAndMillimetres) {
  struct Case {
    double units_per_cm;
    float expected_scale;
  };
  for (const Case& c : {Case{1.0, 0.01f}, Case{0.01, 1.0f}, Case{10.0, 0.001f}}) {
    SCOPED_TRACE(c.units_per_cm);
    auto m = Parse(HumanBvh(c.units_per_cm), BvhImportOptions{});
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    EXPECT_TRUE(m->scale_detected);
    EXPECT_FLOAT_EQ(m->skeleton.unit_scale, c.expected_scale);
    // Whatever the source unit, the result is in metres.
    const Skeleton& s = m->skeleton;
    EXPECT_TRUE(Near(s.joints[0].offset, {0, 0.90f, 0}));
    EXPECT_TRUE(Near(s.joints[s.FindJoint("LeftLeg")].offset, {0, -0.45f, 0}));
    EXPECT_TRUE(Near(s.joints[s.FindJoint("RightArm")].offset, {-0.15f, 0.15f, 0}));
    EXPECT_TRUE(Near(m->clip.root_positions[0], {0.05f, 0.90f, -0.20f}));
  }
}

TEST(BvhReaderTest, DetectUnitScaleWorksOnAnUnscaledSkeleton) {
  // A stick figure: legs of 95 units and arms of 75 from a 60-unit spine.
  auto figure = [](float unit) {
    Skeleton s;
    s.joints = {{"Hips", -1, {0, 0, 0}, {}},
                {"LeftLeg", 0, glm::vec3(10, -50, 0) * unit, {}},
                {"RightLeg", 0, glm::vec3(-10, -50, 0) * unit, {}},
                {"Chest", 0, glm::vec3(0, 60, 0) * unit, {}},
                {"LeftArm", 3, glm::vec3(75, 0, 0) * unit, {}},
                {"RightArm", 3, glm::vec3(-75, 0, 0) * unit, {}}};
    s.end_sites = {{1, glm::vec3(0, -45, 0) * unit}, {2, glm::vec3(0, -45, 0) * unit}};
    return s;
  };
  EXPECT_FLOAT_EQ(DetectUnitScale(figure(1.0f)), 0.01f);    // ~ 240 cm leaf to leaf
  EXPECT_FLOAT_EQ(DetectUnitScale(figure(0.01f)), 1.0f);    // ~ 2.4 m
  EXPECT_FLOAT_EQ(DetectUnitScale(figure(10.0f)), 0.001f);  // ~ 2400 mm
}

TEST(BvhReaderTest, ExplicitScaleIsUsedInsteadOfDetection) {
  auto m = Parse(HumanBvh(1.0), Scale(0.0254f));  // as if the file were in inches
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_FALSE(m->scale_detected);
  EXPECT_FLOAT_EQ(m->skeleton.unit_scale, 0.0254f);
  EXPECT_TRUE(Near(m->skeleton.joints[0].offset, {0, 90 * 0.0254f, 0}));
  EXPECT_TRUE(Near(m->clip.root_positions[0], {5 * 0.0254f, 90 * 0.0254f, -20 * 0.0254f}));

  BvhImportOptions bad = Scale(-1.0f);
  auto negative = Parse(kSmallBvh, bad);
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.status().message().find("scale must be a positive number"), std::string::npos)
      << negative.status().message();
}

TEST(BvhReaderTest, ZUpSourceIsRotatedIntoYUp) {
  // In the file Z is up: the root stands 90 units up (+Z), the child points +X, its end site
  // +Z, and the root turns 90 degrees about the file's up axis.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Arm\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 0 1\n    }\n  }\n  JOINT Front\n  {\n"
      "    OFFSET 0 1 0\n    CHANNELS 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "0 0 90 0 0 0 0 0 0\n"
      "0 0 90 90 0 0 0 0 0\n";
  BvhImportOptions options = Scale(1.0f);
  options.up = UpAxis::kZ;
  auto m = Parse(text, options);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  const Skeleton& s = m->skeleton;
  EXPECT_TRUE(Near(m->clip.root_positions[0], {0, 90, 0}));  // +Z -> +Y
  EXPECT_TRUE(Near(s.joints[1].offset, {1, 0, 0}));          // +X stays +X
  EXPECT_TRUE(Near(s.end_sites[0].offset, {0, 1, 0}));       // +Z -> +Y
  EXPECT_TRUE(Near(s.joints[2].offset, {0, 0, -1}));         // +Y -> -Z (a rotation, no mirror)
  // Turning about the file's up axis is turning about Y: the arm (1, 0, 0) goes to -Z as
  // Ry(90) takes it, and the file's Rz(90) took it to +Y, which is -Z here too.
  const auto world = WorldPose(*m, 1);
  EXPECT_TRUE(SameRotation(Rotation(*m, 1, 0), AxisRotation('Y', 90)));
  EXPECT_TRUE(Near(world[1].position, {0, 90, -1}));
}

// ------------------------------------------------------------------ malformed input

TEST(BvhReaderTest, EmptyFileExpectsHierarchy) {
  EXPECT_TRUE(FailsAt("", 1, {"expected 'HIERARCHY', found end of file"}));
  EXPECT_TRUE(FailsAt("\n\n  \n", 4, {"expected 'HIERARCHY', found end of file"}));
}

TEST(BvhReaderTest, BinaryGarbageFailsCleanlyExpectingHierarchy) {
  std::mt19937 random(12345);
  for (int trial = 0; trial < 50; ++trial) {
    std::string bytes(1 + random() % 4096, '\0');
    for (char& b : bytes) b = static_cast<char>(random() & 0xff);
    if (trial % 2 == 0) bytes[0] = '\0';  // a NUL first
    int line = 1;  // the first token's line: newlines among the leading white space
    for (char b : bytes) {
      if (b != ' ' && b != '\t' && b != '\r' && b != '\n' && b != '\f' && b != '\v') break;
      line += b == '\n';
    }
    auto result = BvhReader().Parse(bytes, "garbage.bin");
    ASSERT_FALSE(result.ok());
    const std::string& message = result.status().message();
    const std::string prefix =
        "garbage.bin:" + std::to_string(line) + ": expected 'HIERARCHY', found ";
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    for (char c : message) {
      EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "unprintable byte in: " << message;
    }
  }
  EXPECT_TRUE(
      FailsAt(std::string("\0\x01\xff", 3), 1, {"expected 'HIERARCHY', found '\\x00\\x01\\xff'"}));
}

TEST(BvhReaderTest, TruncatedMotionSectionNamesTheMissingFrame) {
  // Frames: 4 but three lines; the values are long enough that the byte count could hold four.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "}\nMOTION\nFrames: 4\nFrame Time: 0.0333333\n"
      "1.000 2.000 3.000\n1.000 2.000 3.000\n1.000 2.000 3.000\n";
  // Frame lines are 10 to 12; the end of the file is on line 13, after the last newline.
  EXPECT_TRUE(
      FailsAt(text, 13, {"expected frame 4 of 4, found end of file (truncated MOTION section)"}));
  // Without the final newline the file ends on line 12.
  EXPECT_TRUE(
      FailsAt(text.substr(0, text.size() - 1), 12, {"expected frame 4 of 4, found end of file"}));
}

TEST(BvhReaderTest, FrameLineWithTooFewValues) {
  const std::string text = ReplaceOnce(kSmallBvh, "11 21 31 90", "21 31 90");  // 14 on frame 2
  EXPECT_TRUE(FailsAt(text, LineOf(text, "21 31 90"), {"expected 15 values on frame 2, found 14"}));
}

TEST(BvhReaderTest, FrameLineWithTooManyValues) {
  const std::string text = ReplaceOnce(kSmallBvh, "10 20 30", "7 8 10 20 30");  // 17 on frame 1
  EXPECT_TRUE(FailsAt(text, LineOf(text, "7 8 10"), {"expected 15 values on frame 1, found 17"}));
}

TEST(BvhReaderTest, NonNumericFrameValueIsQuoted) {
  for (std::string bad : {"abc", "1.5x", "nan", "inf", "-", "1,5", "+-5", "--5", "1e"}) {
    SCOPED_TRACE(bad);
    const std::string text =
        ReplaceOnce(kSmallBvh, "11 21 31", "11 21 " + bad);  // value 3, frame 2
    EXPECT_TRUE(FailsAt(text, LineOf(text, "11 21 " + bad),
                        {"expected a number for value 3 of frame 2, found '" + bad + "'"}));
  }
}

TEST(BvhReaderTest, NonNumericOffsetIsQuoted) {
  for (std::string bad : {"2O", "+-20", "nan", "1e"}) {
    SCOPED_TRACE(bad);
    const std::string text = ReplaceOnce(kSmallBvh, "OFFSET 0 20 0", "OFFSET 0 " + bad + " 0");
    EXPECT_TRUE(FailsAt(text, LineOf(text, "OFFSET 0 " + bad),
                        {"expected an OFFSET number, found '" + bad + "'"}));
  }
}

TEST(BvhReaderTest, MissingOpeningBraceAfterJoint) {
  const std::string text = ReplaceOnce(kSmallBvh, "JOINT Head\n    {\n", "JOINT Head\n");
  // Reported at the token found where the '{' should be.
  EXPECT_TRUE(FailsAt(text, LineOf(text, "OFFSET 0 20 0"), {"expected '{', found 'OFFSET'"}));
}

TEST(BvhReaderTest, MissingClosingBraceIsFoundAtMotion) {
  const std::string text = ReplaceOnce(kSmallBvh, "}\nMOTION", "MOTION");
  EXPECT_TRUE(
      FailsAt(text, LineOf(text, "MOTION"), {"expected '}' closing joint 'Hips', found 'MOTION'"}));

  const std::string site =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Xrotation\n"
      "  End Site\n  {\n    OFFSET 0 1 0\nMOTION\nFrames: 1\nFrame Time: 1\n0\n";
  EXPECT_TRUE(
      FailsAt(site, 9, {"expected '}' closing the End Site opened on line 6, found 'MOTION'"}));
}

TEST(BvhReaderTest, UnknownChannelName) {
  const std::string text = ReplaceOnce(kSmallBvh, "Zrotation Xrotation Yrotation\n    JOINT Head",
                                       "Zrotation Xrotaton Yrotation\n    JOINT Head");
  EXPECT_TRUE(FailsAt(text, LineOf(text, "Xrotaton"),
                      {"expected a channel name (Xposition, Yposition, Zposition, Xrotation, "
                       "Yrotation, Zrotation), found 'Xrotaton'"}));
}

TEST(BvhReaderTest, ChannelCountOutsideZeroToSix) {
  const std::string seven =
      RootChannelsBvh("7 Xposition Yposition Zposition Zrotation Xrotation Yrotation Xrotation",
                      "0 0 0 0 0 0 0 0 0 0");
  EXPECT_TRUE(FailsAt(seven, LineOf(seven, "CHANNELS 7"),
                      {"expected a channel count from 0 to 6, found 7"}));
  const std::string negative = RootChannelsBvh("-1", "0 0 0");
  EXPECT_TRUE(FailsAt(negative, LineOf(negative, "CHANNELS -1"),
                      {"expected a channel count from 0 to 6, found -1"}));
  const std::string word = RootChannelsBvh("three Xrotation", "0 0 0");
  EXPECT_TRUE(FailsAt(word, LineOf(word, "CHANNELS three"),
                      {"expected a channel count from 0 to 6, found 'three'"}));
}

TEST(BvhReaderTest, ChannelListedTwice) {
  const std::string text = RootChannelsBvh("3 Zrotation Xrotation Zrotation", "0 0 0 0 0 0");
  EXPECT_TRUE(FailsAt(text, LineOf(text, "CHANNELS 3 Zrotation Xrotation Zrotation"),
                      {"channel 'Zrotation' appears twice"}));
}

TEST(BvhReaderTest, DuplicateJointName) {
  const std::string text = ReplaceOnce(kSmallBvh, "JOINT LeftLeg", "JOINT Spine");
  EXPECT_TRUE(FailsAt(text, LineOf(text, "JOINT Spine", 2), {"duplicate joint name 'Spine'"}));
}

TEST(BvhReaderTest, FramesCountMustBeAPositiveWholeNumber) {
  for (std::string count : {"0", "-3"}) {
    SCOPED_TRACE(count);
    const std::string text = ReplaceOnce(kSmallBvh, "Frames: 2", "Frames: " + count);
    EXPECT_TRUE(FailsAt(text, LineOf(text, "Frames:"), {"Frames: " + count + " is below 1"}));
  }
  const std::string word = ReplaceOnce(kSmallBvh, "Frames: 2", "Frames: two");
  EXPECT_TRUE(
      FailsAt(word, LineOf(word, "Frames:"), {"expected a whole number of frames, found 'two'"}));
  const std::string missing = ReplaceOnce(kSmallBvh, "Frames: 2\n", "");
  EXPECT_TRUE(
      FailsAt(missing, LineOf(missing, "Frame Time"), {"expected 'Frames:', found 'Frame'"}));
}

TEST(BvhReaderTest, AbsurdFramesCountFailsFastWithoutAllocating) {
  // After the Frame Time number come 13 bytes ("\n" and one line of 6 values): at most 1 line.
  auto file = [](std::string_view frames) {
    return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
           "Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: " +
           std::string(frames) + "\nFrame Time: 0.0333333\n0 0 0 0 0 0\n";
  };
  const int frames_line = 8;
  const int frame_time_line = 9;

  // Above the frames limit (WorkLimits: 200 000 by default): rejected by the limit, naming
  // the flag that raises it.
  g_largest_allocation = 0;
  EXPECT_TRUE(FailsAt(file("1000000000"), frames_line,
                      {"Frames: 1000000000 frames is above the limit of 200000 (--max-frames)"}));
  EXPECT_LT(g_largest_allocation.load(), size_t{1} << 20);

  // Within the limit, or with no limit: rejected because the bytes cannot hold that many lines.
  BvhImportOptions unlimited = Scale(1.0f);
  unlimited.limits.max_frames = std::numeric_limits<int64_t>::max();
  unlimited.limits.max_samples = std::numeric_limits<int64_t>::max();
  struct Case {
    std::string count;
    BvhImportOptions options;
  };
  for (const Case& c : {Case{"150000", Scale(1.0f)}, Case{"1000000000", unlimited}}) {
    SCOPED_TRACE(c.count);
    g_largest_allocation = 0;
    EXPECT_TRUE(FailsAt(file(c.count), frame_time_line,
                        {"Frames: " + c.count +
                         " but the rest of the file holds at most 1 frame lines of 6 values"},
                        c.options));
    EXPECT_LT(g_largest_allocation.load(), size_t{1} << 20);
  }
}

TEST(BvhReaderTest, FrameTimeMustBePositive) {
  struct Case {
    std::string time;
    std::string shown;
  };
  for (const Case& c :
       {Case{"0", "0.000000"}, Case{"0.0", "0.000000"}, Case{"-0.0333333", "-0.033333"}}) {
    SCOPED_TRACE(c.time);
    const std::string text =
        ReplaceOnce(kSmallBvh, "Frame Time: 0.0333333", "Frame Time: " + c.time);
    EXPECT_TRUE(FailsAt(text, LineOf(text, "Frame Time"),
                        {"Frame Time must be positive seconds, found " + c.shown}));
  }
  const std::string word = ReplaceOnce(kSmallBvh, "Frame Time: 0.0333333", "Frame Time: fast");
  EXPECT_TRUE(FailsAt(word, LineOf(word, "Frame Time"),
                      {"expected a frame time in seconds, found 'fast'"}));
}

TEST(BvhReaderTest, TextAfterTheLastFrame) {
  // One frame more than Frames: says, after a blank line.
  const std::string text = std::string(kSmallBvh) + "\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  EXPECT_TRUE(
      FailsAt(text, LineOf(text, "11 21 31") + 2,
              {"expected the end of the file after 2 frames (Frames: 2), found more data '0'"}));
  const std::string junk = std::string(kSmallBvh) + "END\n";
  EXPECT_TRUE(FailsAt(junk, LineOf(junk, "END"), {"found more data 'END'"}));
}

// ------------------------------------------------------------------ buffer reuse and files

TEST(BvhReaderTest, ReusedReaderMatchesAFreshReaderAcrossFilesAndFailures) {
  // Fails on frame 2, after the frame arrays were sized for this file.
  const std::string bad_value = ReplaceOnce(kSmallBvh, "11 21 31", "11 abc 31");
  const std::string texts[] = {
      HumanBvh(1.0),           // 17 joints, 54 values
      std::string(kSmallBvh),  // fewer joints and values: stale buffer entries must not leak
      // Spine has no CHANNELS line at all: nothing of the previous file's Spine may remain.
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " JOINT Spine\n {\n  OFFSET 0 10 0\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n1 2 3\n",
      bad_value,
      RootChannelsBvh("6 Yrotation Xposition Zrotation Yposition Xrotation Zposition",
                      "10 1 20 2 30 3 0 0 0"),
      HumanBvh(10.0),
      Crlf(kSmallBvh),
      "HIERARCHY\nROOT X\n{\n",  // fails in the hierarchy
      std::string(kSmallBvh),
  };
  BvhReader reused;
  for (int round = 0; round < 2; ++round) {
    for (size_t i = 0; i < std::size(texts); ++i) {
      SCOPED_TRACE("text " + std::to_string(i));
      auto again = reused.Parse(texts[i], "walk.bvh", {});
      auto fresh = BvhReader().Parse(texts[i], "walk.bvh", {});
      ASSERT_EQ(again.ok(), fresh.ok());
      if (fresh.ok()) {
        ExpectSameMotion(*again, *fresh);
      } else {
        EXPECT_EQ(again.status().message(), fresh.status().message());
      }
    }
  }
}

TEST(BvhReaderTest, ReadFileNamesTheClipAfterTheFileAndLabelsErrorsWithThePath) {
  testing::TempDir dir;
  const std::string path = dir.Write("walk_fast.bvh", std::string(kSmallBvh));
  BvhReader reader;
  auto m = reader.ReadFile(path, Scale(1.0f));
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->clip.name, "walk_fast");
  EXPECT_EQ(m->clip.source_file, "walk_fast.bvh");
  EXPECT_EQ(m->clip.content_hash.rfind("xxh3-128:", 0), 0u) << m->clip.content_hash;
  EXPECT_EQ(reader.last_file_bytes(), kSmallBvh);
  ExpectSameMotion(*m, *Parse(kSmallBvh));

  const std::string bad = ReplaceOnce(kSmallBvh, "11 21 31", "11 2l 31");
  const std::string bad_path = dir.Write("bad.bvh", bad);
  auto failed = reader.ReadFile(bad_path, Scale(1.0f));
  ASSERT_FALSE(failed.ok());
  const std::string prefix = bad_path + ":" + std::to_string(LineOf(bad, "2l")) + ": ";
  EXPECT_EQ(failed.status().message().rfind(prefix, 0), 0u) << failed.status().message();

  // A folder is not a file: an IoError, not an exception or a huge allocation.
  const std::string folder = dir.File("folder.bvh");
  std::filesystem::create_directory(folder);
  Result<ImportedMotion> not_a_file = Status::Internal("not run");
  EXPECT_NO_THROW(not_a_file = reader.ReadFile(folder));
  ASSERT_FALSE(not_a_file.ok());
  EXPECT_EQ(not_a_file.status().code(), StatusCode::kIoError) << not_a_file.status().ToString();
  EXPECT_EQ(not_a_file.status().message().rfind(folder + ": ", 0), 0u)
      << not_a_file.status().message();

  auto missing = reader.ReadFile(dir.File("nope.bvh"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
  EXPECT_NE(missing.status().message().find("nope.bvh: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
