// Forward kinematics against world transforms worked out by hand.
#include "motion/forward_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <string>
#include <vector>

namespace motionkb {
namespace {

constexpr float kHalfPi = std::numbers::pi_v<float> / 2;
const glm::vec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

// Quarter turns (right-handed): Ry90 takes +X to -Z and +Z to +X; Rx90 takes +Y to +Z and
// +Z to -Y; Rz90 takes +X to +Y and +Y to -X.
const glm::quat kIdentity(1, 0, 0, 0);
const glm::quat kRx90 = glm::angleAxis(kHalfPi, kX);
const glm::quat kRy90 = glm::angleAxis(kHalfPi, kY);
const glm::quat kRz90 = glm::angleAxis(kHalfPi, kZ);

// root -> a -> b -> c, a chain.
Skeleton MakeChain() {
  Skeleton s;
  s.name = "chain";
  s.joints = {
      {"root", -1, {0.0f, 0.0f, 0.0f}, std::nullopt},
      {"a", 0, {0.0f, 0.0f, 1.0f}, std::nullopt},
      {"b", 1, {0.0f, 1.0f, 0.0f}, std::nullopt},
      {"c", 2, {0.0f, 0.0f, 0.5f}, std::nullopt},
  };
  return s;
}

// Frame 0: rest pose at the origin. Frame 1: root at (1, 0, 2) turned Ry90, a turned Rx90,
// b turned Rz90, c unrotated.
Clip MakeChainClip() {
  Clip clip;
  clip.name = "chain-clip";
  clip.joint_count = 4;
  clip.fps = 30.0;
  clip.root_positions = {{0, 0, 0}, {1, 0, 2}};
  clip.rotations = {kIdentity, kIdentity, kIdentity, kIdentity,   // frame 0
                    kRy90,     kRx90,     kRz90,     kIdentity};  // frame 1
  return clip;
}

void ExpectVec(const glm::vec3& actual, const glm::vec3& expected, const std::string& what) {
  EXPECT_NEAR(actual.x, expected.x, 1e-5f) << what;
  EXPECT_NEAR(actual.y, expected.y, 1e-5f) << what;
  EXPECT_NEAR(actual.z, expected.z, 1e-5f) << what;
}

// A rotation is pinned by where it sends two axes.
void ExpectRotation(const glm::quat& q, const glm::vec3& x_to, const glm::vec3& y_to,
                    const std::string& what) {
  ExpectVec(q * kX, x_to, what + " (+X)");
  ExpectVec(q * kY, y_to, what + " (+Y)");
}

void ExpectSameTransforms(std::span<const JointTransform> a, std::span<const JointTransform> b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ExpectVec(a[i].position, b[i].position, "position " + std::to_string(i));
    ExpectVec(a[i].rotation * kX, b[i].rotation * kX, "rotation " + std::to_string(i));
    ExpectVec(a[i].rotation * kY, b[i].rotation * kY, "rotation " + std::to_string(i));
  }
}

TEST(ForwardKinematicsTest, RestPoseAddsOffsets) {
  const Skeleton s = MakeChain();
  const Clip clip = MakeChainClip();
  std::vector<JointTransform> world(4);
  ASSERT_TRUE(ComputeWorldPose(s, clip, 0, world).ok());
  ExpectVec(world[0].position, {0, 0, 0}, "root");
  ExpectVec(world[1].position, {0, 0, 1}, "a");
  ExpectVec(world[2].position, {0, 1, 1}, "b");
  ExpectVec(world[3].position, {0, 1, 1.5f}, "c");
  for (int j = 0; j < 4; ++j)
    ExpectRotation(world[j].rotation, kX, kY, "joint " + std::to_string(j));
}

TEST(ForwardKinematicsTest, QuarterTurnsByHand) {
  // root: at (1, 0, 2), world rotation Ry90.
  // a:    root + Ry90 * (0, 0, 1) = (1, 0, 2) + (1, 0, 0) = (2, 0, 2); rotation Ry90 Rx90:
  //       +X -> Ry90(+X) = -Z; +Y -> Ry90(+Z) = +X.
  // b:    a + (Ry90 Rx90) * (0, 1, 0) = (2, 0, 2) + Ry90(+Z) = (3, 0, 2); rotation Ry90 Rx90
  //       Rz90: +X -> Ry90 Rx90 (+Y) = Ry90(+Z) = +X; +Y -> Ry90 Rx90 (-X) = Ry90(-X) = +Z.
  // c:    b + (Ry90 Rx90 Rz90) * (0, 0, 0.5) = (3, 0, 2) + Ry90 Rx90 (0, 0, 0.5)
  //       = (3, 0, 2) + Ry90 (0, -0.5, 0) = (3, -0.5, 2); rotation as b.
  const Skeleton s = MakeChain();
  const Clip clip = MakeChainClip();
  std::vector<JointTransform> world(4);
  ASSERT_TRUE(ComputeWorldPose(s, clip, 1, world).ok());
  ExpectVec(world[0].position, {1, 0, 2}, "root position");
  ExpectVec(world[1].position, {2, 0, 2}, "a position");
  ExpectVec(world[2].position, {3, 0, 2}, "b position");
  ExpectVec(world[3].position, {3, -0.5f, 2}, "c position");
  ExpectRotation(world[0].rotation, -kZ, kY, "root rotation");
  ExpectRotation(world[1].rotation, -kZ, kX, "a rotation");
  ExpectRotation(world[2].rotation, kX, kZ, "b rotation");
  ExpectRotation(world[3].rotation, kX, kZ, "c rotation");
}

TEST(ForwardKinematicsTest, LocalToWorldPoseAndPosesAgree) {
  const Skeleton s = MakeChain();
  const Clip clip = MakeChainClip();
  std::vector<JointTransform> all(2 * 4);
  ASSERT_TRUE(ComputeWorldPoses(s, clip, all).ok());

  const std::vector<int> parents = {-1, 0, 1, 2};
  for (int frame = 0; frame < 2; ++frame) {
    std::vector<JointTransform> one(4);
    ASSERT_TRUE(ComputeWorldPose(s, clip, frame, one).ok());
    ExpectSameTransforms(one, std::span(all).subspan(frame * 4, 4));

    std::vector<glm::vec3> translations = {clip.root_positions[frame], s.joints[1].offset,
                                           s.joints[2].offset, s.joints[3].offset};
    std::vector<JointTransform> local_to_world(4);
    LocalToWorld(parents, std::span(clip.rotations).subspan(frame * 4, 4), translations,
                 local_to_world);
    ExpectSameTransforms(local_to_world, one);
  }
}

TEST(ForwardKinematicsTest, BranchingParents) {
  // root with two children: "left" at +X and "right" at -X; the root turned Ry90 puts them at
  // -Z and +Z.
  Skeleton s;
  s.joints = {{"root", -1, {0, 0, 0}, std::nullopt},
              {"left", 0, {1, 0, 0}, std::nullopt},
              {"right", 0, {-1, 0, 0}, std::nullopt},
              {"right_tip", 2, {0, 2, 0}, std::nullopt}};
  Clip clip;
  clip.joint_count = 4;
  clip.root_positions = {{0, 1, 0}};
  clip.rotations = {kRy90, kIdentity, kRz90, kIdentity};
  std::vector<JointTransform> world(4);
  ASSERT_TRUE(ComputeWorldPose(s, clip, 0, world).ok());
  ExpectVec(world[1].position, {0, 1, -1}, "left");
  ExpectVec(world[2].position, {0, 1, 1}, "right");
  // right_tip: right + (Ry90 Rz90) (0, 2, 0) = right + Ry90 (-2, 0, 0) = right + (0, 0, 2).
  ExpectVec(world[3].position, {0, 1, 3}, "right_tip");
}

TEST(ForwardKinematicsTest, PerJointTranslationsReplaceOffsets) {
  const Skeleton s = MakeChain();
  Clip clip = MakeChainClip();
  // Frame 0 (identity rotations): a moves to (2, 0, 0) from root, b to (0, 3, 0) from a, c to
  // (0, 0, 0.25) from b. Joint 0's entry is unused: the root comes from root_positions.
  clip.translations = {{9, 9, 9},
                       {2, 0, 0},
                       {0, 3, 0},
                       {0, 0, 0.25f},
                       // frame 1: a at (0, 0, 2) from the root; b and c keep the offsets
                       {9, 9, 9},
                       {0, 0, 2},
                       {0, 1, 0},
                       {0, 0, 0.5f}};
  ASSERT_TRUE(clip.Validate(s).ok()) << clip.Validate(s).ToString();
  std::vector<JointTransform> world(4);
  ASSERT_TRUE(ComputeWorldPose(s, clip, 0, world).ok());
  ExpectVec(world[0].position, {0, 0, 0}, "root");
  ExpectVec(world[1].position, {2, 0, 0}, "a");
  ExpectVec(world[2].position, {2, 3, 0}, "b");
  ExpectVec(world[3].position, {2, 3, 0.25f}, "c");

  // Frame 1: a = (1, 0, 2) + Ry90 (0, 0, 2) = (3, 0, 2); then b and c shift by +1 in x
  // compared with QuarterTurnsByHand.
  ASSERT_TRUE(ComputeWorldPose(s, clip, 1, world).ok());
  ExpectVec(world[0].position, {1, 0, 2}, "root");
  ExpectVec(world[1].position, {3, 0, 2}, "a");
  ExpectVec(world[2].position, {4, 0, 2}, "b");
  ExpectVec(world[3].position, {4, -0.5f, 2}, "c");

  std::vector<JointTransform> all(8);
  ASSERT_TRUE(ComputeWorldPoses(s, clip, all).ok());
  ExpectSameTransforms(std::span(all).subspan(4, 4), world);

  EXPECT_EQ(clip.LocalTranslation(s, 0, 2), glm::vec3(0, 3, 0));
  EXPECT_EQ(clip.LocalTranslation(s, 1, 0), glm::vec3(1, 0, 2));
  clip.translations.clear();
  EXPECT_EQ(clip.LocalTranslation(s, 0, 2), glm::vec3(0, 1, 0));
}

TEST(ForwardKinematicsTest, WrongOutputSizesAreErrors) {
  const Skeleton s = MakeChain();
  const Clip clip = MakeChainClip();
  std::vector<JointTransform> three(3), five(5), seven(7), nine(9), none;
  EXPECT_EQ(ComputeWorldPose(s, clip, 0, three).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPose(s, clip, 0, five).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPose(s, clip, 0, none).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPoses(s, clip, seven).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPoses(s, clip, nine).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPoses(s, clip, none).code(), StatusCode::kInvalidArgument);
}

TEST(ForwardKinematicsTest, OutOfRangeFramesAreErrors) {
  const Skeleton s = MakeChain();
  const Clip clip = MakeChainClip();
  std::vector<JointTransform> world(4);
  for (int frame : {-1, 2, 1000}) {
    const Status status = ComputeWorldPose(s, clip, frame, world);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << "frame " << frame;
    EXPECT_NE(status.message().find("chain-clip"), std::string::npos) << status.message();
  }
}

TEST(ForwardKinematicsTest, JointCountMismatchIsAnError) {
  Skeleton s = MakeChain();
  s.joints.pop_back();
  const Clip clip = MakeChainClip();  // 4 joints for a 3-joint skeleton
  std::vector<JointTransform> world(4), all(8);
  EXPECT_EQ(ComputeWorldPose(s, clip, 0, world).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeWorldPoses(s, clip, all).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace motionkb
