// BVH export: a parsed file written back with each rotation order and parsed again must give
// the same skeleton and the same motion (rotations within 1e-4 rad, positions within 1e-5 m).

#include "exporters/bvh_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <random>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "motion/forward_kinematics.h"

namespace motionkb {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kRotationTolerance = 1e-4f;  // radians
constexpr float kPositionTolerance = 1e-5f;  // metres (0.01 mm)

constexpr EulerOrder kAllOrders[] = {EulerOrder::kXYZ, EulerOrder::kXZY, EulerOrder::kYXZ,
                                     EulerOrder::kYZX, EulerOrder::kZXY, EulerOrder::kZYX};

// The angle in radians between two rotations (q and -q are the same rotation).
// Computed in double as 2 atan2(|v|, |w|) of a^-1 b, which stays exact near zero (acos of a
// float dot product cannot resolve angles below ~7e-4 rad).
float RotationAngle(const glm::quat& a, const glm::quat& b) {
  const glm::dquat d =
      glm::conjugate(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
  return static_cast<float>(2.0 *
                            std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w)));
}

BvhImportOptions Centimetres() {
  BvhImportOptions options;
  options.scale = 0.01f;
  return options;
}

// A file that mixes what the exporter must preserve: a rotation-only root (YXZ), a non-root
// joint with 6 channels (so every joint's translation is animated), a joint whose position and
// rotation channels interleave, a joint with no channels, several orders, three End Sites.
// Values per frame: 3 + 6 + 3 + 3 + 0 + 3 + 6 = 24. Centimetres.
constexpr const char* kHierarchy =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 95 0\n"
    "  CHANNELS 3 Yrotation Xrotation Zrotation\n"
    "  JOINT Spine\n"
    "  {\n"
    "    OFFSET 0 10 0\n"
    "    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "    JOINT Head\n"
    "    {\n"
    "      OFFSET 0 40 0\n"
    "      CHANNELS 3 Xrotation Zrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 15 0\n"
    "      }\n"
    "    }\n"
    "    JOINT LeftArm\n"
    "    {\n"
    "      OFFSET 15 30 0\n"
    "      CHANNELS 3 Zrotation Yrotation Xrotation\n"
    "      JOINT LeftHand\n"
    "      {\n"
    "        OFFSET 50 0 0\n"
    "        CHANNELS 0\n"
    "        End Site\n"
    "        {\n"
    "          OFFSET 10 0 0\n"
    "        }\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  JOINT LeftLeg\n"
    "  {\n"
    "    OFFSET 10 -5 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT LeftFoot\n"
    "    {\n"
    "      OFFSET 0 -85 0\n"
    "      CHANNELS 6 Zposition Yrotation Xposition Xrotation Yposition Zrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 -5 15\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "}\n";
constexpr int kValuesPerFrame = 24;
// Value indices (within a frame) of position channels; all others are rotations in degrees.
bool IsPositionValue(int v) { return (v >= 3 && v <= 5) || v == 18 || v == 20 || v == 22; }

// kHierarchy with `frames` frames of random angles over the whole circle and positions
// within +-50 cm, at 30 fps.
std::string SyntheticBvh(int frames, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> angle(-180.0f, 180.0f);
  std::uniform_real_distribution<float> position(-50.0f, 50.0f);
  std::string text = std::string(kHierarchy) + "MOTION\nFrames: " + std::to_string(frames) +
                     "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    for (int v = 0; v < kValuesPerFrame; ++v) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%s%.4f", v == 0 ? "" : " ",
                    IsPositionValue(v) ? position(random) : angle(random));
      text += buffer;
    }
    text += '\n';
  }
  return text;
}

ImportedMotion ParseOrDie(std::string_view text, std::string_view label) {
  BvhReader reader;
  auto motion = reader.Parse(text, label, Centimetres());
  EXPECT_TRUE(motion.ok()) << motion.status().ToString();
  if (!motion.ok()) return {};
  return std::move(motion).value();
}

// Writes `original` with `order`, parses the text again and checks that both agree.
void ExpectRoundTrip(const ImportedMotion& original, EulerOrder order) {
  SCOPED_TRACE(std::string("rotation order ") + std::string(EulerOrderName(order)));
  std::string text;
  BvhExportOptions options;
  options.rotation_order = order;
  Status written = WriteBvh(original.skeleton, original.clip, options, text);
  ASSERT_TRUE(written.ok()) << written.ToString();
  const ImportedMotion copy = ParseOrDie(text, "exported.bvh");
  const Skeleton& a = original.skeleton;
  const Skeleton& b = copy.skeleton;

  // The skeleton: names, parents, offsets and end sites.
  ASSERT_EQ(b.joint_count(), a.joint_count());
  for (int j = 0; j < a.joint_count(); ++j) {
    EXPECT_EQ(b.joints[j].name, a.joints[j].name);
    EXPECT_EQ(b.joints[j].parent, a.joints[j].parent);
    EXPECT_LE(glm::length(b.joints[j].offset - a.joints[j].offset), kPositionTolerance)
        << a.joints[j].name;
  }
  ASSERT_EQ(b.end_sites.size(), a.end_sites.size());
  for (size_t s = 0; s < a.end_sites.size(); ++s) {
    EXPECT_EQ(b.end_sites[s].parent, a.end_sites[s].parent);
    EXPECT_LE(glm::length(b.end_sites[s].offset - a.end_sites[s].offset), kPositionTolerance);
  }

  // Every channel: each joint's local rotation and translation on every frame.
  ASSERT_EQ(copy.clip.frame_count(), original.clip.frame_count());
  EXPECT_EQ(copy.clip.fps, original.clip.fps);
  const int joints = a.joint_count();
  float worst_rotation = 0.0f, worst_world = 0.0f;
  for (int f = 0; f < original.clip.frame_count(); ++f) {
    for (int j = 0; j < joints; ++j) {
      const size_t i = static_cast<size_t>(f) * joints + j;
      const float angle = RotationAngle(copy.clip.rotations[i], original.clip.rotations[i]);
      EXPECT_LE(angle, kRotationTolerance) << "frame " << f << " joint " << a.joints[j].name;
      worst_rotation = std::max(worst_rotation, angle);
      const float distance = glm::length(copy.clip.LocalTranslation(b, f, j) -
                                         original.clip.LocalTranslation(a, f, j));
      EXPECT_LE(distance, kPositionTolerance) << "frame " << f << " joint " << a.joints[j].name;
    }
  }

  // Every joint's world position.
  std::vector<JointTransform> world_a(static_cast<size_t>(original.clip.frame_count()) * joints);
  std::vector<JointTransform> world_b(world_a.size());
  ASSERT_TRUE(ComputeWorldPoses(a, original.clip, world_a).ok());
  ASSERT_TRUE(ComputeWorldPoses(b, copy.clip, world_b).ok());
  for (size_t i = 0; i < world_a.size(); ++i) {
    const float distance = glm::length(world_b[i].position - world_a[i].position);
    EXPECT_LE(distance, kPositionTolerance)
        << "frame " << i / joints << " joint " << a.joints[i % joints].name;
    worst_world = std::max(worst_world, distance);
  }
  // The worst errors, for the XML report (--gtest_output=xml).
  char figures[64];
  std::snprintf(figures, sizeof figures, "rotation %.3g rad, world %.3g m", worst_rotation,
                worst_world);
  ::testing::Test::RecordProperty("worst_" + std::string(EulerOrderName(order)), figures);
}

TEST(BvhWriterTest, RoundTripReproducesEveryChannelAndWorldPositionInEveryOrder) {
  const ImportedMotion original = ParseOrDie(SyntheticBvh(60, 7), "synthetic.bvh");
  ASSERT_TRUE(original.clip.has_translations());
  for (EulerOrder order : kAllOrders) ExpectRoundTrip(original, order);
}

TEST(BvhWriterTest, ExportKeepsJointNamesEndSitesAndCentimetres) {
  const ImportedMotion original = ParseOrDie(SyntheticBvh(2, 3), "synthetic.bvh");
  std::string text;
  ASSERT_TRUE(WriteBvh(original.skeleton, original.clip, {}, text).ok());
  for (const char* name : {"ROOT Hips\n", "JOINT Spine\n", "JOINT Head\n", "JOINT LeftArm\n",
                           "JOINT LeftHand\n", "JOINT LeftLeg\n", "JOINT LeftFoot\n"}) {
    EXPECT_NE(text.find(name), std::string::npos) << name;
  }
  int end_sites = 0;
  for (size_t at = text.find("End Site"); at != std::string::npos;
       at = text.find("End Site", at + 1)) {
    ++end_sites;
  }
  EXPECT_EQ(end_sites, 3);
  // Written in the units the file came in (centimetres): the root's OFFSET is 0 95 0.
  EXPECT_NE(text.find("OFFSET 0 95 0\n"), std::string::npos) << text.substr(0, 200);
  EXPECT_NE(text.find("Frames: 2\n"), std::string::npos);
  // A default export uses ZXY everywhere.
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"),
            std::string::npos);
  EXPECT_EQ(text.find("Yrotation Xrotation Zrotation"), std::string::npos);
}

TEST(BvhWriterTest, RootWithoutTranslationsStillGetsPositionChannels) {
  // Only the root is animated in place: the export gives it 6 channels and the rest 3.
  const char* text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 1 90 2\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.01\n10 20 30 -40 50 -60\n0 0 0 0 0 0\n";
  const ImportedMotion original = ParseOrDie(text, "root.bvh");
  ASSERT_FALSE(original.clip.has_translations());
  std::string out;
  ASSERT_TRUE(WriteBvh(original.skeleton, original.clip, {}, out).ok());
  EXPECT_NE(out.find("CHANNELS 6 Xposition"), std::string::npos);
  EXPECT_NE(out.find("CHANNELS 3 Zrotation"), std::string::npos);
  for (EulerOrder order : kAllOrders) ExpectRoundTrip(original, order);
  const ImportedMotion copy = ParseOrDie(out, "copy.bvh");
  EXPECT_EQ(copy.clip.fps, 100.0);
  EXPECT_LE(glm::length(copy.clip.root_positions[1] - glm::vec3(0.01f, 0.90f, 0.02f)),
            kPositionTolerance);
}

TEST(BvhWriterTest, GimbalLockAnglesStillReproduceTheRotation) {
  // For each order, a root whose own channels are in that order with the middle angle at
  // exactly +-90 degrees (and a little off it); written in the same order the middle angle is
  // at the singularity, where only the sum or difference of the outer two is defined.
  for (EulerOrder order : kAllOrders) {
    const std::string_view name = EulerOrderName(order);
    std::string channels = "CHANNELS 3";
    for (char axis : name) channels += std::string(" ") + axis + "rotation";
    std::string text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 90 0\n  " + channels +
                       "\n  JOINT Head\n  {\n    OFFSET 0 60 0\n    " + channels +
                       "\n    End Site\n    {\n      OFFSET 0 0 20\n    }\n  }\n}\nMOTION\n"
                       "Frames: 6\nFrame Time: 0.0333333\n"
                       "30 90 20 0 90 0\n"
                       "-40 -90 10 170 -90 -170\n"
                       "0 90 0 -120 89.999 45\n"
                       "15 -89.99 -75 60 90.0 60\n"
                       "90 90 90 -90 -90 -90\n"
                       "180 90 -180 45 -90 45\n";
    const ImportedMotion original = ParseOrDie(text, "gimbal.bvh");
    ExpectRoundTrip(original, order);
    // And written in every other order too.
    for (EulerOrder other : kAllOrders) {
      if (other != order) ExpectRoundTrip(original, other);
    }
  }
}

TEST(BvhWriterTest, RejectsAClipThatDoesNotFitTheSkeleton) {
  ImportedMotion motion = ParseOrDie(SyntheticBvh(2, 1), "synthetic.bvh");
  motion.clip.rotations.pop_back();
  std::string text = "untouched";
  Status status = WriteBvh(motion.skeleton, motion.clip, {}, text);
  EXPECT_FALSE(status.ok());
}

}  // namespace
}  // namespace motionkb
