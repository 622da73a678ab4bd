// Joint limits (motion/joint_limits.h): checking clips against per-axis Euler ranges (both
// decompositions, angle wrap, gimbal lock), the report, reject messages and clamping.
#include "motion/joint_limits.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace motionkb {
namespace {

constexpr float kDeg = static_cast<float>(std::numbers::pi / 180.0);

// Root, "Hip" (free), "Knee" with limits in `order`.
Skeleton Leg(EulerOrder order, glm::vec3 min_deg, glm::vec3 max_deg) {
  Skeleton skeleton;
  skeleton.joints.push_back({"Root", -1, {0.0f, 1.0f, 0.0f}, std::nullopt});
  skeleton.joints.push_back({"Hip", 0, {0.1f, 0.0f, 0.0f}, std::nullopt});
  skeleton.joints.push_back(
      {"Knee", 1, {0.0f, -0.4f, 0.0f}, JointLimits{order, min_deg * kDeg, max_deg * kDeg}});
  return skeleton;
}

// One frame per entry: the knee at the given Euler angles (degrees, in `order`); the hip turns.
Clip KneeClip(EulerOrder order, const std::vector<glm::vec3>& knee_deg) {
  Clip clip;
  clip.name = "knee";
  clip.joint_count = 3;
  for (size_t f = 0; f < knee_deg.size(); ++f) {
    clip.root_positions.emplace_back(0.0f, 1.0f, 0.0f);
    clip.rotations.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
    clip.rotations.push_back(glm::angleAxis(0.1f * f, glm::vec3(0.0f, 1.0f, 0.0f)));
    clip.rotations.push_back(QuatFromEuler(order, knee_deg[f] * kDeg));
  }
  return clip;
}

TEST(JointLimitsTest, PolicyNamesRoundTrip) {
  for (LimitPolicy policy : {LimitPolicy::kReport, LimitPolicy::kClamp, LimitPolicy::kReject}) {
    auto parsed = ParseLimitPolicy(LimitPolicyName(policy));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, policy);
  }
  EXPECT_EQ(*ParseLimitPolicy("Clamp"), LimitPolicy::kClamp);
  auto bad = ParseLimitPolicy("ignore");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'ignore'"), std::string::npos);
}

TEST(JointLimitsTest, ReportListsJointFrameAndAxisBeyondTheMiddleAxisQuarterTurn) {
  // ZXY: X is the middle axis; a knee bends to 150 degrees, beyond the +-90 that a plain Euler
  // decomposition gives the middle angle.
  const Skeleton skeleton = Leg(EulerOrder::kZXY, {-10, -5, -10}, {10, 150, 10});
  const Clip clip =
      KneeClip(EulerOrder::kZXY,
               {{0, 0, 0}, {5, 120, -5}, {0, 149, 0}, {0, 160, 0}, {12, 30, 0}, {0, -20, 0}});
  const LimitReport report = CheckJointLimits(skeleton, clip);
  ASSERT_EQ(report.violations, 3);
  ASSERT_EQ(report.listed.size(), 3u);
  EXPECT_EQ(report.listed[0].joint, 2);
  EXPECT_EQ(report.listed[0].frame, 3);
  EXPECT_EQ(report.listed[0].axis, 1);
  EXPECT_NEAR(report.listed[0].angle, 160 * kDeg, 1e-4);
  EXPECT_NEAR(report.listed[0].max, 150 * kDeg, 1e-6);
  EXPECT_EQ(report.listed[1].frame, 4);
  EXPECT_EQ(report.listed[1].axis, 0);
  EXPECT_NEAR(report.listed[1].angle, 12 * kDeg, 1e-4);
  EXPECT_EQ(report.listed[2].frame, 5);
  EXPECT_NEAR(report.listed[2].angle, -20 * kDeg, 1e-4);
  EXPECT_NEAR(report.worst_excess, 15 * kDeg, 1e-4);
  EXPECT_EQ(DescribeViolation(skeleton, report.listed[0]),
            "joint 'Knee' frame 3: x angle 160.0 deg outside -5.0..150.0 deg");
  // max_listed caps the list, not the count.
  const LimitReport one = CheckJointLimits(skeleton, clip, 1);
  EXPECT_EQ(one.violations, 3);
  EXPECT_EQ(one.listed.size(), 1u);
}

TEST(JointLimitsTest, AngleWrapRangesNearAHalfTurnWork) {
  // -170..170 on the first axis (Z in ZXY) and a range across the half turn on the last (Y).
  const Skeleton skeleton = Leg(EulerOrder::kZXY, {-170, -30, 100}, {170, 30, 260});
  const Clip clip = KneeClip(
      EulerOrder::kZXY,
      {{160, 0, 180}, {-160, 0, -170}, {175, 0, 120}, {-175, 0, 250}, {0, 0, 90}, {0, 0, -95}});
  const LimitReport report = CheckJointLimits(skeleton, clip);
  ASSERT_EQ(report.violations, 4) << DescribeViolation(skeleton, report.listed[0]);
  EXPECT_EQ(report.listed[0].frame, 2);
  EXPECT_EQ(report.listed[0].axis, 0);
  EXPECT_NEAR(report.listed[0].angle, 175 * kDeg, 1e-4);
  EXPECT_EQ(report.listed[1].frame, 3);
  EXPECT_NEAR(report.listed[1].angle, -175 * kDeg, 1e-4);
  EXPECT_EQ(report.listed[2].frame, 4);
  EXPECT_EQ(report.listed[2].axis, 2);
  EXPECT_NEAR(report.listed[2].angle, 90 * kDeg, 1e-4);
  EXPECT_EQ(report.listed[3].frame, 5);
  EXPECT_NEAR(report.listed[3].angle, 265 * kDeg, 1e-4);  // -95 is 265, 5 past 260
}

TEST(JointLimitsTest, GimbalLockSplitsTheFreeAngleToFitTheLimits) {
  // Middle axis at exactly 90 degrees: only first + last (or first - last) is defined. 30 and
  // -20 fit -40..40 each; the decomposition's own split (50 and 0) would not.
  for (EulerOrder order : {EulerOrder::kZXY, EulerOrder::kXYZ, EulerOrder::kYZX}) {
    const Skeleton skeleton = Leg(order, {-40, -10, -40}, {40, 100, 40});
    // (50, 90, 0) is the same rotation as (30, 90, 20) or (25, 90, 25): it fits too.
    const Clip clip =
        KneeClip(order, {{30, 90, -20}, {-35, 90, 30}, {60, 90, 60}, {50, 90, 0}, {0, 90, -70}});
    const LimitReport report = CheckJointLimits(skeleton, clip);
    EXPECT_EQ(report.violations, 1) << EulerOrderName(order);
    ASSERT_FALSE(report.listed.empty());
    EXPECT_EQ(report.listed[0].frame, 2) << EulerOrderName(order);
  }
}

TEST(JointLimitsTest, AnglesInsideTheirRangesNeverViolate) {
  std::mt19937 rng(17);
  for (int o = 0; o < 6; ++o) {
    const auto order = static_cast<EulerOrder>(o);
    const glm::vec3 lo(-120, -60, -170), hi(45, 150, 170);
    const Skeleton skeleton = Leg(order, lo, hi);
    std::vector<glm::vec3> angles;
    for (int i = 0; i < 300; ++i) {
      glm::vec3 a;
      for (int k = 0; k < 3; ++k) a[k] = std::uniform_real_distribution<float>(lo[k], hi[k])(rng);
      angles.push_back(a);
    }
    const LimitReport report = CheckJointLimits(skeleton, KneeClip(order, angles));
    EXPECT_EQ(report.violations, 0)
        << EulerOrderName(order) << ": "
        << (report.ok() ? "" : DescribeViolation(skeleton, report.listed[0]));
  }
}

TEST(JointLimitsTest, RejectNamesJointFrameAxisAndDegrees) {
  const Skeleton skeleton = Leg(EulerOrder::kZXY, {-10, -5, -10}, {10, 150, 10});
  Clip clip = KneeClip(EulerOrder::kZXY, {{0, 10, 0}, {0, 171.3f, 0}});
  LimitReport report;
  Status status = ApplyLimitPolicy(LimitPolicy::kReject, skeleton, &clip, &report);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("joint 'Knee' frame 1: x angle 171.3 deg outside -5.0..150.0"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(report.violations, 1);
  // Report stores as it is.
  const Clip before = clip;
  EXPECT_TRUE(ApplyLimitPolicy(LimitPolicy::kReport, skeleton, &clip, nullptr).ok());
  testing::ExpectSameBits(clip.rotations, before.rotations, "report leaves the clip alone");
}

TEST(JointLimitsTest, ClampBringsEveryAngleInRangeAndLeavesTheRestBitIdentical) {
  const Skeleton skeleton = Leg(EulerOrder::kZXY, {-10, -5, -10}, {10, 150, 10});
  const Clip original = KneeClip(
      EulerOrder::kZXY,
      {{0, 10, 0}, {3, 171, -2}, {-25, 40, 4}, {0, 100, 0}, {15, -30, 20}, {-10, 150, 10}});
  Clip clip = original;
  LimitReport report;
  ASSERT_TRUE(ApplyLimitPolicy(LimitPolicy::kClamp, skeleton, &clip, &report).ok());
  EXPECT_EQ(report.violations, 5);  // what was clamped: frames 1, 2, 4 (x3)
  EXPECT_TRUE(CheckJointLimits(skeleton, clip).ok())
      << DescribeViolation(skeleton, CheckJointLimits(skeleton, clip).listed[0]);
  for (int f = 0; f < clip.frame_count(); ++f) {
    for (int j = 0; j < 3; ++j) {
      const glm::quat& a = clip.rotations[f * 3 + j];
      const glm::quat& b = original.rotations[f * 3 + j];
      // Bit for bit: compare each float's bits (-0.0 and 0.0 differ).
      bool changed = false;
      for (int k = 0; k < 4; ++k) {
        changed = changed || std::bit_cast<uint32_t>(a[k]) != std::bit_cast<uint32_t>(b[k]);
      }
      EXPECT_EQ(changed, j == 2 && (f == 1 || f == 2 || f == 4)) << "frame " << f << " joint " << j;
    }
  }
  // The clamped rotation is the one the clamped angles describe.
  const glm::quat expected = QuatFromEuler(EulerOrder::kZXY, glm::vec3(3, 150, -2) * kDeg);
  EXPECT_GT(std::abs(glm::dot(clip.rotations[1 * 3 + 2], expected)), 1.0f - 1e-6f);
  EXPECT_GE(glm::dot(clip.rotations[1 * 3 + 2], original.rotations[1 * 3 + 2]), 0.0f);
}

}  // namespace
}  // namespace motionkb
