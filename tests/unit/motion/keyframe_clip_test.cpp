// Keyframe clips (motion/keyframe_clip.h): validation naming the joint and key, baking dense
// frames through the B-splines (keys hit, one hemisphere, loops closing with root drift, fast
// spins from few keys), and keys clamped into joint limits with the bake clamping overshoot.
#include "motion/keyframe_clip.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <string>

#include "motion/bspline.h"
#include "motion/joint_limits.h"
#include "motion/rotation_spline.h"

namespace motionkb {
namespace {

// A chain of `joints` joints, 10 cm apart, named J0, J1, ...
Skeleton Chain(int joints) {
  Skeleton skeleton;
  skeleton.name = "chain";
  for (int j = 0; j < joints; ++j) {
    Joint joint;
    joint.name = "J";
    joint.name += std::to_string(j);  // not "J" + ...: GCC 12 -O3 warns falsely (bug 105651)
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

// The signed turn (radians) of joint j about the world axis `axis` over the baked frames, summed
// frame to frame so that whole turns count.
double TurnOverFrames(const Clip& clip, int j, const glm::vec3& axis) {
  double turn = 0.0;
  const int joints = clip.joint_count;
  for (int f = 1; f < clip.frame_count(); ++f) {
    const glm::dquat a(clip.rotations[(f - 1) * joints + j]);
    const glm::dquat b(clip.rotations[f * joints + j]);
    turn += 2.0 * glm::dot(QuatLog(b * glm::conjugate(a)), glm::dvec3(axis));
  }
  return turn;
}

TEST(KeyframeClipTest, FastSpinsAndSwingsBakeFromTwoOrThreeKeys) {
  const Skeleton skeleton = Chain(3);
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  const glm::vec3 side(1.0f, 0.0f, 0.0f);
  const float pi = std::numbers::pi_v<float>;
  KeyframeClip keys;
  keys.name = "spin";
  keys.fps = 30.0;
  keys.duration = 1.0;
  keys.rotation_keys.resize(3);
  // Joint 0: a 340 degree spin in three keys (170 degrees a step); joint 1: an arm swing of
  // 120 degrees out and back; joint 2: two keys 175 degrees apart.
  keys.rotation_keys[0] = {
      {0.0, Rot(0.0f, up)}, {0.5, Rot(170.0f * pi / 180, up)}, {1.0, Rot(340.0f * pi / 180, up)}};
  keys.rotation_keys[1] = {{0.0, Rot(-0.2f, side)},
                           {0.4, Rot(-0.2f + 120.0f * pi / 180, side)},
                           {1.0, Rot(-0.2f, side)}};
  keys.rotation_keys[2] = {{0.2, Rot(0.0f, up)}, {0.8, Rot(175.0f * pi / 180, up)}};
  auto clip = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  for (int j = 0; j < 3; ++j) {
    for (const RotationKey& key : keys.rotation_keys[j]) {
      const int f = static_cast<int>(std::lround(key.time * keys.fps));
      EXPECT_LT(AngleBetween(clip->rotations[f * 3 + j], key.rotation), 1e-4)
          << "joint " << j << " frame " << f;
    }
    for (int f = 1; f < clip->frame_count(); ++f) {
      EXPECT_GT(glm::dot(clip->rotations[f * 3 + j], clip->rotations[(f - 1) * 3 + j]), 0.0f)
          << "joint " << j << " flips at frame " << f;
    }
  }
  // Each turns the way it was keyed: the spin the long way round in shorter-arc steps.
  EXPECT_NEAR(TurnOverFrames(*clip, 0, up), 340.0 * std::numbers::pi / 180, 1e-3);
  EXPECT_NEAR(TurnOverFrames(*clip, 1, side), 0.0, 1e-3);
  EXPECT_NEAR(TurnOverFrames(*clip, 2, up), 175.0 * std::numbers::pi / 180, 1e-3);

  // A loop spinning a whole turn, keyed at 0, 120, 240 and 360 degrees: it turns once per
  // cycle, evenly, and its last frame is its first.
  KeyframeClip loop;
  loop.name = "turntable";
  loop.fps = 30.0;
  loop.duration = 1.2;
  loop.loop = true;
  loop.rotation_keys.resize(3);
  for (int i = 0; i <= 3; ++i) {
    loop.rotation_keys[0].push_back({0.4 * i, Rot(2.0f * pi * static_cast<float>(i) / 3, up)});
  }
  auto spun = BakeKeyframeClip(loop, skeleton);
  ASSERT_TRUE(spun.ok()) << spun.status().ToString();
  EXPECT_NEAR(TurnOverFrames(*spun, 0, up), 2.0 * std::numbers::pi, 1e-3);
  const int last = spun->frame_count() - 1;
  EXPECT_LT(AngleBetween(spun->rotations[last * 3], spun->rotations[0]), 1e-4);
  const double step = 2.0 * std::numbers::pi / last;
  for (int f = 1; f <= last; ++f) {
    EXPECT_NEAR(AngleBetween(spun->rotations[(f - 1) * 3], spun->rotations[f * 3]), step, 1e-4)
        << "frame " << f;
  }

  // Keys a half turn apart say nothing about which way to turn: an error naming joint and keys.
  KeyframeClip half = keys;
  half.rotation_keys[2][1].rotation = Rot(pi, up);
  auto refused = BakeKeyframeClip(half, skeleton);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("joint 'J2' keys 0 and 1 are 180.0 deg apart"),
            std::string::npos)
      << refused.status().message();
}

// The same float bits in every component.
bool SameBits(const glm::quat& a, const glm::quat& b) {
  for (int k = 0; k < 4; ++k) {
    if (std::bit_cast<uint32_t>(a[k]) != std::bit_cast<uint32_t>(b[k])) return false;
  }
  return true;
}

// A chain whose J1 is a knee: its x angle (the middle of ZXY) within -5..150 degrees, z and y
// within 30.
Skeleton WithKnee() {
  Skeleton skeleton = Chain(3);
  const float deg = std::numbers::pi_v<float> / 180.0f;
  skeleton.joints[1].limits = JointLimits{EulerOrder::kZXY, glm::vec3(-30.0f, -5.0f, -30.0f) * deg,
                                          glm::vec3(30.0f, 150.0f, 30.0f) * deg};
  return skeleton;
}

TEST(KeyframeClipTest, ClampedKeysStayKeysAndTheBakeClampsWhatTheCurvesOvershoot) {
  const Skeleton skeleton = WithKnee();
  const glm::vec3 knee_axis(1.0f, 0.0f, 0.0f);
  const float deg = std::numbers::pi_v<float> / 180.0f;
  KeyframeClip keys;
  keys.name = "kick";
  keys.fps = 30.0;
  keys.duration = 1.0;
  keys.rotation_keys.resize(3);
  // The knee bends to 165 degrees (15 past its limit) and back; J2 has no limits.
  keys.rotation_keys[1] = {{0.0, Rot(10.0f * deg, knee_axis)},
                           {0.3, Rot(140.0f * deg, knee_axis)},
                           {0.5, Rot(165.0f * deg, knee_axis)},
                           {0.7, Rot(145.0f * deg, knee_axis)},
                           {1.0, Rot(0.0f, knee_axis)}};
  keys.rotation_keys[2] = {{0.0, Rot(0.0f, knee_axis)}, {1.0, Rot(170.0f * deg, knee_axis)}};
  const KeyframeClip authored = keys;
  auto raw = BakeKeyframeClip(authored, skeleton);
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  ASSERT_FALSE(CheckJointLimits(skeleton, *raw).ok());

  EXPECT_EQ(ClampKeysToLimits(skeleton, keys), 1);
  EXPECT_TRUE(keys.clamp_to_limits);
  // Only the key outside its limits changed; it now sits on the limit.
  for (int j = 0; j < 3; ++j) {
    ASSERT_EQ(keys.rotation_keys[j].size(), authored.rotation_keys[j].size());
    for (size_t i = 0; i < keys.rotation_keys[j].size(); ++i) {
      EXPECT_EQ(keys.rotation_keys[j][i].time, authored.rotation_keys[j][i].time);
      if (j == 1 && i == 2) continue;
      EXPECT_EQ(keys.rotation_keys[j][i].rotation, authored.rotation_keys[j][i].rotation)
          << "joint " << j << " key " << i;
    }
  }
  EXPECT_NEAR(AngleBetween(keys.rotation_keys[1][2].rotation, Rot(150.0f * deg, knee_axis)), 0.0,
              1e-4);

  // The curve through the clamped keys still overshoots 150 degrees beside key 2 ...
  KeyframeClip unclamped_bake = keys;
  unclamped_bake.clamp_to_limits = false;
  auto overshooting = BakeKeyframeClip(unclamped_bake, skeleton);
  ASSERT_TRUE(overshooting.ok());
  const LimitReport overshoot = CheckJointLimits(skeleton, *overshooting);
  EXPECT_GT(overshoot.violations, 0);
  // ... and the bake with clamp_to_limits clamps those frames, leaves every other frame as the
  // curve has it, and gives the same bits every time.
  auto clip = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_TRUE(CheckJointLimits(skeleton, *clip).ok());
  std::vector<bool> outside(clip->frame_count(), false);
  for (const LimitViolation& v : CheckJointLimits(skeleton, *overshooting, 1000).listed) {
    outside[v.frame] = true;
  }
  for (int f = 0; f < clip->frame_count(); ++f) {
    for (int j = 0; j < 3; ++j) {
      const glm::quat& a = clip->rotations[f * 3 + j];
      const glm::quat& b = overshooting->rotations[f * 3 + j];
      if (j == 1 && outside[f]) {
        EXPECT_LT(AngleBetween(a, b), 0.2) << "frame " << f;  // clamped, not replaced
      } else {
        EXPECT_TRUE(SameBits(a, b)) << "joint " << j << " frame " << f;
      }
    }
  }
  auto again = BakeKeyframeClip(keys, skeleton);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(std::memcmp(again->rotations.data(), clip->rotations.data(),
                        clip->rotations.size() * sizeof(glm::quat)),
            0);

  // A skeleton without limits: nothing to clamp, the flag changes nothing.
  KeyframeClip free = authored;
  const Skeleton plain = Chain(3);
  EXPECT_EQ(ClampKeysToLimits(plain, free), 0);
  auto free_clip = BakeKeyframeClip(free, plain);
  auto plain_clip = BakeKeyframeClip(authored, plain);
  ASSERT_TRUE(free_clip.ok() && plain_clip.ok());
  EXPECT_EQ(std::memcmp(free_clip->rotations.data(), plain_clip->rotations.data(),
                        plain_clip->rotations.size() * sizeof(glm::quat)),
            0);
}

// A joint without limits may hold more keys than every limited joint: its keys are left alone
// (and, under ASan, nothing is read or written past the scratch frames of the limited ones).
TEST(KeyframeClipTest, ClampLeavesTheKeysOfJointsWithoutLimitsAloneHoweverManyTheyAre) {
  const Skeleton skeleton = WithKnee();
  const glm::vec3 knee_axis(1.0f, 0.0f, 0.0f);
  const float deg = std::numbers::pi_v<float> / 180.0f;
  KeyframeClip keys;
  keys.name = "swing";
  keys.fps = 30.0;
  keys.duration = 1.0;
  keys.rotation_keys.resize(3);
  keys.rotation_keys[1] = {{0.0, Rot(165.0f * deg, knee_axis)}, {1.0, Rot(10.0f * deg, knee_axis)}};
  for (int i = 0; i < 6; ++i) {
    keys.rotation_keys[2].push_back({i / 5.0, Rot((20.0f + 25.0f * i) * deg, knee_axis)});
  }
  const KeyframeClip authored = keys;
  EXPECT_EQ(ClampKeysToLimits(skeleton, keys), 1);
  EXPECT_NEAR(AngleBetween(keys.rotation_keys[1][0].rotation, Rot(150.0f * deg, knee_axis)), 0.0,
              1e-4);
  ASSERT_EQ(keys.rotation_keys[2].size(), authored.rotation_keys[2].size());
  for (size_t i = 0; i < keys.rotation_keys[2].size(); ++i) {
    EXPECT_EQ(keys.rotation_keys[2][i].rotation, authored.rotation_keys[2][i].rotation)
        << "key " << i;
  }
}

}  // namespace
}  // namespace motionkb
