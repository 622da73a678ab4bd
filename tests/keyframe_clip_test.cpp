// Keyframe clips (db/keyframe_clip.h): validation naming the joint and key, and baking dense
// frames through the B-splines (keys hit, one hemisphere, loops closing with root drift).
#include "db/keyframe_clip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <string>

#include "db/bspline.h"

namespace motionkb {
namespace {

// A chain of `joints` joints, 10 cm apart, named J0, J1, ...
Skeleton Chain(int joints) {
  Skeleton skeleton;
  skeleton.name = "chain";
  for (int j = 0; j < joints; ++j) {
    Joint joint;
    joint.name = "J" + std::to_string(j);
    joint.parent = j - 1;
    joint.offset = j == 0 ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(0.0f, 0.1f, 0.0f);
    skeleton.joints.push_back(joint);
  }
  return skeleton;
}

glm::quat Rot(float angle, glm::vec3 axis) { return glm::angleAxis(angle, glm::normalize(axis)); }

double AngleBetween(const glm::quat& a, const glm::quat& b) {
  return 2.0 * glm::length(QuatLog(glm::conjugate(glm::dquat(a)) * glm::dquat(b)));
}

// Keys at non-uniform times on every joint but the last (which keeps the rest pose).
KeyframeClip Authored(const Skeleton& skeleton, bool loop) {
  KeyframeClip clip;
  clip.name = "wave";
  clip.group = "authored/tests";
  clip.skeleton_id = 7;
  clip.fps = 30.0;
  clip.duration = 2.0;
  clip.loop = loop;
  clip.tags = {{"style", "test"}};
  clip.description = "a test wave";
  const std::vector<double> times = {0.0, 0.3, 0.5, 1.1, 1.6, 2.0};
  clip.rotation_keys.resize(skeleton.joint_count());
  for (int j = 0; j + 1 < skeleton.joint_count(); ++j) {
    for (size_t i = 0; i < times.size(); ++i) {
      const float a = 0.5f * std::sin(static_cast<float>(times[i] * 3.14159 + j));
      glm::quat q = Rot(a, {1.0f, 0.3f * j, 0.2f});
      if (loop && i + 1 == times.size()) q = clip.rotation_keys[j].front().rotation;
      if (i % 2 == 1) q = -q;  // sign flips between keys must not matter
      clip.rotation_keys[j].push_back({times[i], q});
    }
  }
  for (size_t i = 0; i < times.size(); ++i) {
    const float t = static_cast<float>(times[i]);
    clip.root_keys.push_back({times[i], {0.1f * std::sin(3.0f * t), 0.9f, 1.2f * t}});
  }
  if (loop) clip.root_keys.back().position.x = clip.root_keys.front().position.x;
  return clip;
}

TEST(KeyframeClipTest, FrameCountRoundsDurationTimesFps) {
  KeyframeClip clip;
  clip.fps = 30.0;
  clip.duration = 2.0;
  EXPECT_EQ(clip.frame_count(), 61);
  clip.duration = 1.01;
  EXPECT_EQ(clip.frame_count(), 31);
  clip.fps = 24.0;
  clip.duration = 0.5;
  EXPECT_EQ(clip.frame_count(), 13);
}

TEST(KeyframeClipTest, ValidateNamesTheJointAndKey) {
  const Skeleton skeleton = Chain(4);
  KeyframeClip good = Authored(skeleton, false);
  ASSERT_TRUE(good.Validate(skeleton).ok()) << good.Validate(skeleton).ToString();

  KeyframeClip same = good;
  same.rotation_keys[2][3].time = same.rotation_keys[2][2].time;
  Status status = same.Validate(skeleton);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("joint 'J2' key 3"), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("same time as key 2"), std::string::npos) << status.message();

  KeyframeClip outside = good;
  outside.rotation_keys[1].back().time = 2.5;
  status = outside.Validate(skeleton);
  EXPECT_NE(status.message().find("joint 'J1' key 5"), std::string::npos) << status.message();

  KeyframeClip not_unit = good;
  not_unit.rotation_keys[0][1].rotation = glm::quat(2.0f, 0.0f, 0.0f, 0.0f);
  status = not_unit.Validate(skeleton);
  EXPECT_NE(status.message().find("joint 'J0' key 1: rotation is not a unit quaternion"),
            std::string::npos)
      << status.message();

  KeyframeClip tracks = good;
  tracks.rotation_keys.pop_back();
  EXPECT_NE(tracks.Validate(skeleton).message().find("3 rotation tracks"), std::string::npos);

  KeyframeClip root = good;
  root.root_keys[2].time = root.root_keys[1].time - 0.1;
  EXPECT_NE(root.Validate(skeleton).message().find("root key 2"), std::string::npos);

  KeyframeClip fps = good;
  fps.fps = 0.0;
  EXPECT_NE(fps.Validate(skeleton).message().find("fps"), std::string::npos);
  KeyframeClip duration = good;
  duration.duration = -1.0;
  EXPECT_NE(duration.Validate(skeleton).message().find("duration"), std::string::npos);

  // A loop's key at the end must repeat its key at 0.
  KeyframeClip seam = Authored(skeleton, true);
  ASSERT_TRUE(seam.Validate(skeleton).ok()) << seam.Validate(skeleton).ToString();
  seam.rotation_keys[1].back().rotation = Rot(0.5f, {0.0f, 1.0f, 0.0f});
  status = seam.Validate(skeleton);
  EXPECT_NE(status.message().find("joint 'J1' key 5"), std::string::npos) << status.message();

  // Baking reports the same errors.
  auto baked = BakeKeyframeClip(same, skeleton);
  ASSERT_FALSE(baked.ok());
  EXPECT_NE(baked.status().message().find("joint 'J2' key 3"), std::string::npos);
}

TEST(KeyframeClipTest, BakePassesThroughKeysInOneHemisphere) {
  const Skeleton skeleton = Chain(5);
  const KeyframeClip keys = Authored(skeleton, false);
  auto clip = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_TRUE(clip->Validate(skeleton).ok());
  EXPECT_EQ(clip->frame_count(), keys.frame_count());
  EXPECT_EQ(clip->joint_count, 5);
  EXPECT_EQ(clip->name, keys.name);
  EXPECT_EQ(clip->group, keys.group);
  EXPECT_EQ(clip->skeleton_id, keys.skeleton_id);
  EXPECT_EQ(clip->tags, keys.tags);
  EXPECT_EQ(clip->description, keys.description);
  EXPECT_DOUBLE_EQ(clip->fps, keys.fps);
  EXPECT_FALSE(clip->has_translations());
  const int joints = clip->joint_count;
  // Every key time here falls on a frame: the frame shows the key.
  for (int j = 0; j < joints; ++j) {
    for (const RotationKey& key : keys.rotation_keys[j]) {
      const int f = static_cast<int>(std::lround(key.time * keys.fps));
      EXPECT_LT(AngleBetween(clip->rotations[f * joints + j], key.rotation), 1e-4)
          << "joint " << j << " frame " << f;
    }
  }
  for (const PositionKey& key : keys.root_keys) {
    const int f = static_cast<int>(std::lround(key.time * keys.fps));
    EXPECT_LT(glm::length(clip->root_positions[f] - key.position), 1e-5) << "frame " << f;
  }
  // The joint without keys holds the rest pose; no frame flips hemisphere.
  for (int f = 0; f < clip->frame_count(); ++f) {
    EXPECT_EQ(clip->rotations[f * joints + joints - 1], glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    for (int j = 0; f > 0 && j < joints; ++j) {
      EXPECT_GT(glm::dot(clip->rotations[f * joints + j], clip->rotations[(f - 1) * joints + j]),
                0.0f)
          << "joint " << j << " frame " << f;
    }
  }
}

TEST(KeyframeClipTest, LoopClosesAndTheRootAdvancesByItsDrift) {
  const Skeleton skeleton = Chain(3);
  const KeyframeClip keys = Authored(skeleton, true);
  auto clip = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const int joints = clip->joint_count;
  const int last = clip->frame_count() - 1;
  for (int j = 0; j < joints; ++j) {
    EXPECT_LT(AngleBetween(clip->rotations[last * joints + j], clip->rotations[j]), 1e-5)
        << "joint " << j;
  }
  const glm::vec3 drift = keys.root_keys.back().position - keys.root_keys.front().position;
  EXPECT_LT(glm::length(clip->root_positions[last] - clip->root_positions[0] - drift), 1e-5);
  // Velocity continues across the seam: the change of the per-frame rotation step across it is
  // no larger than the changes inside the clip (a kink would change it by a whole step).
  auto step = [&](int from, int to, int j) {
    return QuatLog(glm::conjugate(glm::dquat(clip->rotations[from * joints + j])) *
                   glm::dquat(clip->rotations[to * joints + j]));
  };
  for (int j = 0; j < joints; ++j) {
    double inside = 1e-5;
    for (int f = 1; f + 1 < last; ++f) {
      inside = std::max(inside, glm::length(step(f, f + 1, j) - step(f - 1, f, j)));
    }
    const double seam = glm::length(step(0, 1, j) - step(last - 1, last, j));
    EXPECT_LT(seam, 1.5 * inside) << "joint " << j << ": steps " << glm::length(step(0, 1, j));
  }
  const glm::vec3 step_in = clip->root_positions[last] - clip->root_positions[last - 1];
  const glm::vec3 step_out = clip->root_positions[1] - clip->root_positions[0];
  EXPECT_LT(glm::length(step_in - step_out), 0.05f * glm::length(step_out) + 1e-5f);
}

TEST(KeyframeClipTest, EdgeCasesOneKeyTwoKeysNoRootKeys) {
  const Skeleton skeleton = Chain(2);
  KeyframeClip keys;
  keys.name = "edge";
  keys.fps = 10.0;
  keys.duration = 1.0;
  keys.rotation_keys.resize(2);
  keys.rotation_keys[0] = {{0.4, Rot(0.7f, {0, 1, 0})}};
  keys.rotation_keys[1] = {{0.0, Rot(0.0f, {1, 0, 0})}, {1.0, Rot(1.0f, {1, 0, 0})}};
  auto clip = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  for (int f = 0; f < clip->frame_count(); ++f) {
    // One key: constant. Two keys: the rotation turns at constant speed about one axis.
    EXPECT_LT(AngleBetween(clip->rotations[f * 2], Rot(0.7f, {0, 1, 0})), 1e-5);
    EXPECT_LT(AngleBetween(clip->rotations[f * 2 + 1], Rot(0.1f * f, {1, 0, 0})), 1e-3)
        << "frame " << f;
    // No root keys: the root stays at the skeleton's rest offset.
    EXPECT_EQ(clip->root_positions[f], skeleton.joints[0].offset);
  }
}

}  // namespace
}  // namespace motionkb
