// The variants generator itself: each variant is the motion it claims to be, judged from the
// world positions of every joint, so that tests built on it test the jobs and not the variant.

#include "tests/support/clip_variants.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <vector>

#include "importers/bvh_reader.h"
#include "motion/forward_kinematics.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb::testing {
namespace {

std::vector<JointTransform> World(const ClipVariant& v) {
  std::vector<JointTransform> world(static_cast<size_t>(v.clip.frame_count()) * v.clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(v.skeleton, v.clip, world).ok());
  return world;
}

SyntheticGait Walk() {
  GaitSpec spec;
  spec.seconds = 2.0;
  spec.turn_rate = 0.3;
  return MakeGait(spec);
}

TEST(ClipVariantsTest, RotatedAboutVerticalTurnsAndMovesEveryJoint) {
  const SyntheticGait gait = Walk();
  const ClipVariant original{gait.skeleton, gait.clip};
  const glm::vec3 shift(2.0f, 0.0f, -3.0f);
  const ClipVariant turned = RotatedAboutVertical(gait.skeleton, gait.clip, 2.0, shift);
  ASSERT_TRUE(turned.clip.Validate(turned.skeleton).ok());
  const auto a = World(original);
  const auto b = World(turned);
  const glm::quat turn = glm::angleAxis(2.0f, glm::vec3(0, 1, 0));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const glm::vec3 expected = turn * a[i].position + shift;
    ASSERT_LT(glm::length(b[i].position - expected), 1e-4f) << "world entry " << i;
  }
  // A left turn of 2 rad: a point on +Z goes to (sin 2, 0, cos 2).
  const glm::vec3 z = turn * glm::vec3(0, 0, 1);
  EXPECT_NEAR(z.x, std::sin(2.0), 1e-5);
  EXPECT_NEAR(z.z, std::cos(2.0), 1e-5);
}

TEST(ClipVariantsTest, StaticRootCarriesTheSameWorldMotionOnAChild) {
  const SyntheticGait gait = Walk();
  const ClipVariant rigged = WithStaticRoot(gait.skeleton, gait.clip);
  ASSERT_TRUE(rigged.skeleton.Validate().ok());
  ASSERT_TRUE(rigged.clip.Validate(rigged.skeleton).ok());
  EXPECT_EQ(rigged.skeleton.joints[0].name, "joint_Root");
  EXPECT_EQ(rigged.skeleton.joints[1].name, gait.skeleton.joints[0].name);
  const auto a = World({gait.skeleton, gait.clip});
  const auto b = World(rigged);
  const int n = gait.clip.joint_count;
  for (int f = 0; f < gait.clip.frame_count(); ++f) {
    EXPECT_EQ(rigged.clip.root_positions[f], glm::vec3(0.0f)) << "frame " << f;
    for (int j = 0; j < n; ++j) {
      const glm::vec3 pa = a[static_cast<size_t>(f) * n + j].position;
      const glm::vec3 pb = b[static_cast<size_t>(f) * (n + 1) + j + 1].position;
      ASSERT_LT(glm::length(pa - pb), 1e-4f) << "frame " << f << " joint " << j;
    }
  }
}

TEST(ClipVariantsTest, BvhInOtherUnitsReadsBackAsTheSameMetresWithTheUnitGiven) {
  const SyntheticGait gait = Walk();
  for (const double unit : {0.01, kInch, kCmuUnit, kFoot}) {
    const std::string text = BvhText(gait.skeleton, gait.clip, unit);
    BvhReader reader;
    BvhImportOptions options;
    options.scale = static_cast<float>(unit);
    auto read = reader.Parse(text, "variant.bvh", options);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    const ClipVariant back{read->skeleton, read->clip};
    const auto a = World({gait.skeleton, gait.clip});
    const auto b = World(back);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); i += 7) {
      ASSERT_LT(glm::length(a[i].position - b[i].position), 1e-3f) << "unit " << unit;
    }
  }
}

TEST(ClipVariantsTest, ScaledAndRenamedKeepTheStructureTheyPromise) {
  const SyntheticGait gait = Walk();
  const ClipVariant big = Scaled(gait.skeleton, gait.clip, 1.08);
  EXPECT_NEAR(big.skeleton.joints[2].offset.y, gait.skeleton.joints[2].offset.y * 1.08, 1e-5);
  EXPECT_FALSE(big.skeleton.SameStructure(gait.skeleton, 0.001f));
  const ClipVariant renamed =
      RenamedJoints(gait.skeleton, gait.clip, [](const std::string& n) { return "rig:" + n; });
  EXPECT_EQ(renamed.skeleton.joints[0].name, "rig:" + gait.skeleton.joints[0].name);
  EXPECT_TRUE(renamed.skeleton.Validate().ok());
}

}  // namespace
}  // namespace motionkb::testing
