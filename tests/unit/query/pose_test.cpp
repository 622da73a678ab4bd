// Sampling and blending poses (query/pose.h): frame times, interpolation accuracy against an
// exact double-precision slerp, loop and clamp, weights, hemispheres, masks and bad input.

#include "query/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "motion/forward_kinematics.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

// Rotation angle between two unit quaternions, radians, in double (robust near 0).
double AngleBetween(const glm::quat& a, const glm::quat& b) {
  const glm::dquat r = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
  const double v = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
  return 2.0 * std::atan2(v, std::abs(r.w));
}

// Exact shortest-arc slerp in double precision.
glm::dquat ReferenceSlerp(const glm::quat& a, const glm::quat& b, double alpha) {
  glm::dquat da = glm::normalize(glm::dquat(a)), db = glm::normalize(glm::dquat(b));
  double d = glm::dot(da, db);
  if (d < 0) {
    db = -db;
    d = -d;
  }
  // Below 1e-6 rad apart lerp is exact to 1e-18.
  if (d > 1.0 - 1e-13) return glm::normalize(da * (1 - alpha) + db * alpha);
  const double theta = std::acos(d);
  return da * (std::sin((1 - alpha) * theta) / std::sin(theta)) +
         db * (std::sin(alpha * theta) / std::sin(theta));
}

glm::quat RandomRotation(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}

// A clip of the synthetic humanoid with random rotations; consecutive frames up to
// `max_step` radians apart per joint; the root walks along +X.
Clip RandomClip(const Skeleton& skeleton, int frames, float max_step, unsigned seed,
                bool with_translations = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Clip clip;
  clip.name = "random";
  clip.joint_count = skeleton.joint_count();
  clip.fps = 30.0;
  std::vector<glm::quat> current(clip.joint_count);
  for (auto& q : current) q = RandomRotation(rng);
  for (int f = 0; f < frames; ++f) {
    clip.root_positions.emplace_back(0.05f * f, 0.9f + 0.01f * u(rng), 0.002f * f);
    for (int j = 0; j < clip.joint_count; ++j) {
      const glm::vec3 axis = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + 0.01f);
      current[j] = glm::normalize(current[j] * glm::angleAxis(max_step * u(rng), axis));
      // Flip signs now and then: the sampler must take the shortest arc anyway.
      clip.rotations.push_back((f + j) % 3 == 0 ? -current[j] : current[j]);
      if (with_translations) {
        clip.translations.push_back(j == 0 ? glm::vec3(0.0f)
                                           : skeleton.joints[j].offset * (1.0f + 0.1f * u(rng)));
      }
    }
  }
  return clip;
}

struct PoseBuffers {
  glm::vec3 root{0.0f};
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  explicit PoseBuffers(int joints) : rotations(joints), translations(joints) {}
  PoseSpan Span() { return {&root, rotations, translations}; }
  PoseView View() const { return {root, rotations, translations}; }
};

class PoseTest : public ::testing::Test {
 protected:
  Skeleton skeleton_ = testing::SyntheticHumanoid();
  int joints_ = skeleton_.joint_count();
};

TEST(FastSlerpTest, WithinOneTenThousandthRadianOfExactSlerpAtEveryAngle) {
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int pair = 0; pair < 4000; ++pair) {
    const glm::quat a = RandomRotation(rng);
    // Angles from tiny to nearly opposite, both signs of b.
    const float angle = 3.14f * static_cast<float>(pair % 400) / 400.0f + 1e-4f;
    const glm::vec3 axis = glm::normalize(glm::vec3(RandomRotation(rng).x, 0.3f, -0.5f));
    glm::quat b = a * glm::angleAxis(angle, axis);
    if (pair % 2) b = -b;
    for (int k = 0; k <= 20; ++k) {
      const float alpha = static_cast<float>(k) / 20.0f;
      const glm::dquat exact = ReferenceSlerp(a, b, alpha);
      const double err = AngleBetween(glm::quat(exact), FastSlerp(a, b, alpha));
      worst = std::max(worst, err);
    }
  }
  EXPECT_LT(worst, 1e-4) << "worst FastSlerp error " << worst << " rad";
}

TEST(FastSlerpTest, EndsAreTheInputsUpToSign) {
  const glm::quat a = glm::angleAxis(0.4f, glm::vec3(0, 1, 0));
  const glm::quat b = glm::angleAxis(1.1f, glm::normalize(glm::vec3(1, 1, 0)));
  EXPECT_LT(AngleBetween(FastSlerp(a, b, 0.0f), a), 1e-6);
  EXPECT_LT(AngleBetween(FastSlerp(a, b, 1.0f), b), 1e-6);
  EXPECT_LT(AngleBetween(FastSlerp(a, -b, 1.0f), b), 1e-6);
  EXPECT_NEAR(glm::length(FastSlerp(a, b, 0.37f)), 1.0f, 1e-6f);
}

TEST_F(PoseTest, AtFrameTimesEqualsTheFramesBitForBit) {
  const Clip clip = RandomClip(skeleton_, 40, 0.2f, 1, /*with_translations=*/true);
  PoseBuffers pose(joints_);
  for (int f = 0; f < clip.frame_count(); ++f) {
    const double t = f / clip.fps;
    ASSERT_TRUE(SamplePose(clip, skeleton_, t, TimeWrap::kClamp, pose.Span()).ok());
    EXPECT_EQ(pose.root, clip.root_positions[f]) << f;
    EXPECT_EQ(std::memcmp(pose.rotations.data(), clip.rotations.data() + f * joints_,
                          sizeof(glm::quat) * joints_),
              0)
        << f;
    for (int j = 1; j < joints_; ++j) {
      EXPECT_EQ(pose.translations[j], clip.translations[f * joints_ + j]) << f << " " << j;
    }
    EXPECT_EQ(pose.translations[0], clip.root_positions[f]);
  }
}

TEST_F(PoseTest, BetweenFramesSlerpsRotationsAndLerpsPositions) {
  const Clip clip = RandomClip(skeleton_, 30, 0.6f, 2, /*with_translations=*/true);
  PoseBuffers pose(joints_);
  double worst = 0.0;
  for (int f = 0; f + 1 < clip.frame_count(); ++f) {
    for (double alpha : {0.1, 0.25, 0.5, 0.8, 0.97}) {
      const double t = (f + alpha) / clip.fps;
      ASSERT_TRUE(SamplePose(clip, skeleton_, t, TimeWrap::kClamp, pose.Span()).ok());
      const glm::vec3 root = clip.root_positions[f] * static_cast<float>(1 - alpha) +
                             clip.root_positions[f + 1] * static_cast<float>(alpha);
      EXPECT_NEAR(glm::distance(pose.root, root), 0.0f, 1e-5f);
      for (int j = 0; j < joints_; ++j) {
        const glm::dquat exact = ReferenceSlerp(clip.rotations[f * joints_ + j],
                                                clip.rotations[(f + 1) * joints_ + j], alpha);
        worst = std::max(worst, AngleBetween(glm::quat(exact), pose.rotations[j]));
        if (j > 0) {
          const glm::vec3 tr =
              glm::mix(clip.translations[f * joints_ + j], clip.translations[(f + 1) * joints_ + j],
                       static_cast<float>(alpha));
          EXPECT_NEAR(glm::distance(pose.translations[j], tr), 0.0f, 1e-6f);
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-4);
}

TEST_F(PoseTest, WithoutAnimatedTranslationsGivesTheSkeletonOffsets) {
  const Clip clip = RandomClip(skeleton_, 5, 0.2f, 3);
  PoseBuffers pose(joints_);
  ASSERT_TRUE(SamplePose(clip, skeleton_, 0.05, TimeWrap::kClamp, pose.Span()).ok());
  for (int j = 1; j < joints_; ++j) EXPECT_EQ(pose.translations[j], skeleton_.joints[j].offset);
  EXPECT_EQ(pose.translations[0], pose.root);
  // Translations may be skipped.
  ASSERT_TRUE(
      SamplePose(clip, skeleton_, 0.05, TimeWrap::kClamp, {&pose.root, pose.rotations, {}}).ok());
}

TEST_F(PoseTest, ClampHoldsTheEnds) {
  const Clip clip = RandomClip(skeleton_, 10, 0.2f, 4);
  PoseBuffers pose(joints_);
  ASSERT_TRUE(SamplePose(clip, skeleton_, -3.0, TimeWrap::kClamp, pose.Span()).ok());
  EXPECT_EQ(pose.root, clip.root_positions[0]);
  EXPECT_EQ(pose.rotations[5], clip.rotations[5]);
  ASSERT_TRUE(SamplePose(clip, skeleton_, 100.0, TimeWrap::kClamp, pose.Span()).ok());
  EXPECT_EQ(pose.root, clip.root_positions[9]);
  EXPECT_EQ(pose.rotations[5], clip.rotations[9 * joints_ + 5]);
}

TEST_F(PoseTest, LoopWrapsRotationsAndContinuesTheRoot) {
  const Clip clip = RandomClip(skeleton_, 11, 0.2f, 5);
  const double duration = clip.duration_seconds();
  const glm::vec3 per_cycle = clip.root_positions.back() - clip.root_positions.front();
  PoseBuffers a(joints_), b(joints_);
  for (double t : {0.0, 0.07, 0.15, 0.3, duration - 0.01}) {
    ASSERT_TRUE(SamplePose(clip, skeleton_, t, TimeWrap::kLoop, a.Span()).ok());
    for (int cycle : {-2, -1, 1, 3}) {
      ASSERT_TRUE(
          SamplePose(clip, skeleton_, t + cycle * duration, TimeWrap::kLoop, b.Span()).ok());
      const glm::vec3 expected = a.root + static_cast<float>(cycle) * per_cycle;
      EXPECT_NEAR(glm::distance(b.root, expected), 0.0f, 1e-4f) << t << " cycle " << cycle;
      for (int j = 0; j < joints_; ++j) {
        EXPECT_LT(AngleBetween(a.rotations[j], b.rotations[j]), 1e-3) << t << " " << cycle;
      }
    }
  }
  // Just past the end the root keeps going (no jump back to the start) and the pose is the
  // first frame's, shifted by one cycle.
  ASSERT_TRUE(SamplePose(clip, skeleton_, duration, TimeWrap::kLoop, a.Span()).ok());
  EXPECT_NEAR(glm::distance(a.root, clip.root_positions.back()), 0.0f, 1e-5f);
  for (int j = 0; j < joints_; ++j)
    EXPECT_LT(AngleBetween(a.rotations[j], clip.rotations[j]), 1e-6);
  ASSERT_TRUE(
      SamplePose(clip, skeleton_, duration + 0.5 / clip.fps, TimeWrap::kLoop, b.Span()).ok());
  EXPECT_LT(glm::distance(a.root, b.root), 0.1f);
}

TEST_F(PoseTest, OneFrameClipIsThatFrameAtAnyTime) {
  const Clip clip = RandomClip(skeleton_, 1, 0.2f, 6);
  PoseBuffers pose(joints_);
  for (TimeWrap wrap : {TimeWrap::kClamp, TimeWrap::kLoop}) {
    ASSERT_TRUE(SamplePose(clip, skeleton_, 12.3, wrap, pose.Span()).ok());
    EXPECT_EQ(pose.root, clip.root_positions[0]);
    EXPECT_EQ(pose.rotations[3], clip.rotations[3]);
  }
}

TEST_F(PoseTest, SampleRejectsBadInput) {
  const Clip clip = RandomClip(skeleton_, 5, 0.2f, 7);
  PoseBuffers pose(joints_);
  std::vector<glm::quat> short_rotations(joints_ - 1);
  Status s = SamplePose(clip, skeleton_, 0.0, TimeWrap::kClamp,
                        {&pose.root, short_rotations, pose.translations});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("rotations"), std::string::npos) << s.message();
  std::vector<glm::vec3> short_translations(2);
  s = SamplePose(clip, skeleton_, 0.0, TimeWrap::kClamp,
                 {&pose.root, pose.rotations, short_translations});
  EXPECT_NE(s.message().find("translations"), std::string::npos) << s.message();
  s = SamplePose(clip, skeleton_, 0.0, TimeWrap::kClamp, {nullptr, pose.rotations, {}});
  EXPECT_NE(s.message().find("root_position"), std::string::npos) << s.message();
  s = SamplePose(clip, skeleton_, std::nan(""), TimeWrap::kLoop, pose.Span());
  EXPECT_NE(s.message().find("finite"), std::string::npos) << s.message();
  s = SamplePose(clip, skeleton_, INFINITY, TimeWrap::kClamp, pose.Span());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  Clip empty;
  empty.name = "empty";
  empty.joint_count = joints_;
  s = SamplePose(empty, skeleton_, 0.0, TimeWrap::kClamp, pose.Span());
  EXPECT_NE(s.message().find("'empty' has no frames"), std::string::npos) << s.message();
  Clip other = clip;
  other.joint_count = 3;
  s = SamplePose(other, skeleton_, 0.0, TimeWrap::kClamp, pose.Span());
  EXPECT_NE(s.message().find("3 joints"), std::string::npos) << s.message();
}

class BlendTest : public PoseTest {
 protected:
  // Poses of the random clip at frames 0, 5, 10, ...
  std::vector<PoseBuffers> Poses(int n) {
    const Clip clip = RandomClip(skeleton_, 5 * n, 0.3f, 11, true);
    std::vector<PoseBuffers> poses;
    for (int i = 0; i < n; ++i) {
      poses.emplace_back(joints_);
      EXPECT_TRUE(
          SamplePose(clip, skeleton_, 5 * i / clip.fps, TimeWrap::kClamp, poses.back().Span())
              .ok());
    }
    return poses;
  }
};

TEST_F(BlendTest, WeightsAreNormalised) {
  auto poses = Poses(3);
  const std::vector<PoseView> views = {poses[0].View(), poses[1].View(), poses[2].View()};
  PoseBuffers a(joints_), b(joints_);
  const std::vector<float> w1 = {0.2f, 0.3f, 0.5f};
  const std::vector<float> w2 = {2.0f, 3.0f, 5.0f};
  ASSERT_TRUE(BlendPoses(views, w1, {}, a.Span()).ok());
  ASSERT_TRUE(BlendPoses(views, w2, {}, b.Span()).ok());
  EXPECT_NEAR(glm::distance(a.root, b.root), 0.0f, 1e-5f);
  const glm::vec3 root = 0.2f * poses[0].root + 0.3f * poses[1].root + 0.5f * poses[2].root;
  EXPECT_NEAR(glm::distance(a.root, root), 0.0f, 1e-5f);
  for (int j = 0; j < joints_; ++j) {
    EXPECT_LT(AngleBetween(a.rotations[j], b.rotations[j]), 1e-5);
    EXPECT_NEAR(glm::length(a.rotations[j]), 1.0f, 1e-5f);
    // Against the definition: normalize(sum of w_i * q_i, each on pose 2's hemisphere).
    glm::dquat sum(0, 0, 0, 0);
    for (int i = 0; i < 3; ++i) {
      glm::dquat q(poses[i].rotations[j]);
      if (glm::dot(q, glm::dquat(poses[2].rotations[j])) < 0) q = -q;
      sum += q * static_cast<double>(w1[i]);
    }
    EXPECT_LT(AngleBetween(glm::quat(glm::normalize(sum)), a.rotations[j]), 1e-5);
  }
  for (int j = 1; j < joints_; ++j) {
    const glm::vec3 t = 0.2f * poses[0].translations[j] + 0.3f * poses[1].translations[j] +
                        0.5f * poses[2].translations[j];
    EXPECT_NEAR(glm::distance(a.translations[j], t), 0.0f, 1e-5f);
  }
}

TEST_F(BlendTest, OneWeightGivesThatPoseAndTwoPosesMatchSlerpClosely) {
  auto poses = Poses(2);
  const std::vector<PoseView> views = {poses[0].View(), poses[1].View()};
  PoseBuffers out(joints_);
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{0.0f, 1.0f}, {}, out.Span()).ok());
  EXPECT_EQ(out.root, poses[1].root);
  for (int j = 0; j < joints_; ++j)
    EXPECT_LT(AngleBetween(out.rotations[j], poses[1].rotations[j]), 1e-6);
  // Halfway: normalised averaging of two quaternions is exactly the slerp midpoint.
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{0.5f, 0.5f}, {}, out.Span()).ok());
  for (int j = 0; j < joints_; ++j) {
    const glm::dquat mid = ReferenceSlerp(poses[0].rotations[j], poses[1].rotations[j], 0.5);
    EXPECT_LT(AngleBetween(glm::quat(mid), out.rotations[j]), 1e-5);
  }
}

TEST_F(BlendTest, OppositeSignsOfOneRotationBlendToIt) {
  auto poses = Poses(2);
  poses[1] = poses[0];
  for (auto& q : poses[1].rotations) q = -q;
  const std::vector<PoseView> views = {poses[0].View(), poses[1].View()};
  PoseBuffers out(joints_);
  for (float w : {0.5f, 0.3f, 0.7f}) {
    ASSERT_TRUE(BlendPoses(views, std::vector<float>{w, 1.0f - w}, {}, out.Span()).ok());
    for (int j = 0; j < joints_; ++j) {
      EXPECT_LT(AngleBetween(out.rotations[j], poses[0].rotations[j]), 1e-6) << w << " " << j;
    }
  }
}

TEST_F(BlendTest, JointMasksLayerLegsAndUpperBody) {
  auto poses = Poses(2);
  const std::vector<PoseView> views = {poses[0].View(), poses[1].View()};
  // Legs (the hips' subtrees) from pose 0, everything else from pose 1.
  std::vector<bool> leg(joints_, false);
  for (int j = 0; j < joints_; ++j) {
    const std::string& name = skeleton_.joints[j].name;
    const int parent = skeleton_.joints[j].parent;
    leg[j] = name.find("Up") != std::string::npos || name.find("Leg") != std::string::npos ||
             (parent >= 0 && leg[parent]);
  }
  ASSERT_GT(std::count(leg.begin(), leg.end(), true), 3);
  std::vector<float> mask(2 * joints_);
  for (int j = 0; j < joints_; ++j) {
    mask[j] = leg[j] ? 1.0f : 0.0f;
    mask[joints_ + j] = leg[j] ? 0.0f : 1.0f;
  }
  PoseBuffers out(joints_);
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{1.0f, 1.0f}, mask, out.Span()).ok());
  for (int j = 0; j < joints_; ++j) {
    const PoseBuffers& from = leg[j] ? poses[0] : poses[1];
    EXPECT_LT(AngleBetween(out.rotations[j], from.rotations[j]), 1e-6) << skeleton_.joints[j].name;
    if (j > 0) {
      EXPECT_EQ(out.translations[j], from.translations[j]);
    }
  }
  EXPECT_EQ(out.root, poses[1].root);  // joint 0 is not a leg: pose 1's root
  // A joint nobody weighs takes pose 0's value.
  std::fill(mask.begin(), mask.end(), 0.0f);
  mask[joints_ + 0] = 1.0f;
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{1.0f, 1.0f}, mask, out.Span()).ok());
  EXPECT_EQ(out.rotations[4], poses[0].rotations[4]);
  EXPECT_EQ(out.root, poses[1].root);
  // A half mask equals an unmasked 50/50 blend on that joint.
  std::fill(mask.begin(), mask.end(), 0.5f);
  PoseBuffers plain(joints_);
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{0.3f, 0.7f}, mask, out.Span()).ok());
  ASSERT_TRUE(BlendPoses(views, std::vector<float>{0.3f, 0.7f}, {}, plain.Span()).ok());
  for (int j = 0; j < joints_; ++j)
    EXPECT_LT(AngleBetween(out.rotations[j], plain.rotations[j]), 1e-6);
  EXPECT_NEAR(glm::distance(out.root, plain.root), 0.0f, 1e-6f);
}

TEST_F(BlendTest, BlendRejectsBadInput) {
  auto poses = Poses(2);
  std::vector<PoseView> views = {poses[0].View(), poses[1].View()};
  PoseBuffers out(joints_);
  auto message = [&](std::vector<float> w, std::vector<float> mask = {}) {
    const Status s = BlendPoses(views, w, mask, out.Span());
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  EXPECT_NE(message({0.0f, 0.0f}).find("sum to 0"), std::string::npos);
  EXPECT_NE(message({1.0f, -0.5f}).find("pose 1"), std::string::npos);
  EXPECT_NE(message({1.0f, NAN}).find("not finite"), std::string::npos);
  EXPECT_NE(message({1.0f}).find("1 entries for 2 poses"), std::string::npos);
  EXPECT_NE(message({1.0f, 1.0f}, std::vector<float>(3)).find("joint_weights"), std::string::npos);
  std::vector<float> mask(2 * joints_, 1.0f);
  mask[joints_ + 2] = -1.0f;
  EXPECT_NE(message({1.0f, 1.0f}, mask).find("pose 1, joint 2"), std::string::npos);
  std::vector<glm::quat> short_rotations(2);
  views[1].rotations = short_rotations;
  EXPECT_NE(message({1.0f, 1.0f}).find("pose 1 rotations"), std::string::npos);
  views[1] = poses[1].View();
  views[1].translations = {};
  EXPECT_NE(message({1.0f, 1.0f}).find("pose 1 translations"), std::string::npos);
  // Without output translations, poses need none.
  EXPECT_TRUE(
      BlendPoses(views, std::vector<float>{1.0f, 1.0f}, {}, {&out.root, out.rotations, {}}).ok());
  EXPECT_EQ(BlendPoses({}, {}, {}, out.Span()).code(), StatusCode::kInvalidArgument);
}

TEST_F(PoseTest, SampledPoseFeedsForwardKinematics) {
  const Clip clip = RandomClip(skeleton_, 8, 0.2f, 9);
  PoseBuffers pose(joints_);
  ASSERT_TRUE(SamplePose(clip, skeleton_, 3.0 / clip.fps, TimeWrap::kClamp, pose.Span()).ok());
  std::vector<int> parents;
  for (const Joint& j : skeleton_.joints) parents.push_back(j.parent);
  std::vector<JointTransform> world(joints_), expected(joints_);
  LocalToWorld(parents, pose.rotations, pose.translations, world);
  ASSERT_TRUE(ComputeWorldPose(skeleton_, clip, 3, expected).ok());
  for (int j = 0; j < joints_; ++j) {
    EXPECT_NEAR(glm::distance(world[j].position, expected[j].position), 0.0f, 1e-6f);
  }
}

}  // namespace
}  // namespace motionkb
