// Motion quality (query/motion_quality.h): foot skate with known truth on synthetic gaits,
// continuity (NaN, flips, jumps), joint limits; and the skate bound of transitions on
// synthetic clips (on the Bandai walks and runs: tests/integration/bandai_query_test.cpp).

#include "query/motion_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "motion/feet.h"
#include "tests/support/query_checks.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::Analyze;
using testing::ExpectTransitionSkateBound;
using testing::GaitSpec;
using testing::MakeGait;

TEST(FootSkateTest, PlantedFeetDoNotSkate) {
  const auto gait = MakeGait(GaitSpec{});
  const ClipAnalysis analysis = Analyze(gait.skeleton, gait.clip);
  auto skate = MeasureFootSkate(gait.skeleton, gait.clip, DetectFeet(gait.skeleton), analysis);
  ASSERT_TRUE(skate.ok()) << skate.status().ToString();
  ASSERT_GT(skate->contacts, 6);
  EXPECT_LT(skate->max_cm, 0.05);
}

TEST(FootSkateTest, ASlidingRootSkatesByItsTravelDuringEachContact) {
  const auto gait = MakeGait(GaitSpec{});
  const ClipAnalysis analysis = Analyze(gait.skeleton, gait.clip);
  Clip sliding = gait.clip;
  for (int f = 0; f < sliding.frame_count(); ++f) {
    sliding.root_positions[f] += glm::vec3(0.006f * f, 0.0f, 0.008f * f);  // 1 cm per frame
  }
  // The contacts of the clean clip, the frames of the sliding one.
  auto skate = MeasureFootSkate(gait.skeleton, sliding, DetectFeet(gait.skeleton), analysis);
  ASSERT_TRUE(skate.ok()) << skate.status().ToString();
  ASSERT_EQ(skate->contacts, static_cast<int>(analysis.contacts.size()));
  double sum = 0.0, max = 0.0;
  for (size_t c = 0; c < analysis.contacts.size(); ++c) {
    const double expected = analysis.contacts[c].last - analysis.contacts[c].first;  // cm
    EXPECT_NEAR(skate->per_contact[c].cm, expected, 0.05) << c;
    sum += expected;
    max = std::max(max, expected);
  }
  EXPECT_NEAR(skate->mean_cm, sum / analysis.contacts.size(), 0.05);
  EXPECT_NEAR(skate->max_cm, max, 0.05);
  EXPECT_LE(skate->p95_cm, skate->max_cm);
  // A window counts only its own frame steps.
  const FootContact& c = analysis.contacts[2];
  auto window = MeasureFootSkate(gait.skeleton, sliding, DetectFeet(gait.skeleton), analysis,
                                 c.first, c.first + 2);
  ASSERT_TRUE(window.ok());
  int seen = 0;
  for (const ContactSkate& s : window->per_contact) {
    if (s.first == c.first && s.foot == c.foot) {
      EXPECT_NEAR(s.cm, 2.0, 0.05);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 1);
}

TEST(FootSkateTest, RejectsMissingFeetAndAnotherClipsAnalysis) {
  const auto gait = MakeGait(GaitSpec{});
  ClipAnalysis analysis = Analyze(gait.skeleton, gait.clip);
  SkeletonFeet none;
  none.note = "no joint named like a left foot";
  auto skate = MeasureFootSkate(gait.skeleton, gait.clip, none, analysis);
  ASSERT_FALSE(skate.ok());
  EXPECT_NE(skate.status().message().find("no joint named like a left foot"), std::string::npos);
  analysis.frame_count += 1;
  skate = MeasureFootSkate(gait.skeleton, gait.clip, DetectFeet(gait.skeleton), analysis);
  ASSERT_FALSE(skate.ok());
  EXPECT_NE(skate.status().message().find("frames"), std::string::npos);
}

TEST(ContinuityTest, FindsNaNsFlipsAndJumps) {
  const auto gait = MakeGait(GaitSpec{});
  const int joints = gait.clip.joint_count;
  ContinuityReport clean = MeasureContinuity(gait.skeleton, gait.clip);
  EXPECT_TRUE(clean.finite);
  EXPECT_EQ(clean.first_non_finite, -1);
  EXPECT_LT(clean.max_step_rad, 0.3);
  EXPECT_TRUE(clean.limits.ok());

  Clip flipped = gait.clip;
  flipped.rotations[10 * joints + 3] = -flipped.rotations[10 * joints + 3];
  const ContinuityReport f = MeasureContinuity(gait.skeleton, flipped);
  EXPECT_EQ(f.sign_flips, clean.sign_flips + 2);
  EXPECT_NEAR(f.max_step_rad, clean.max_step_rad, 1e-6);  // a flip is the same rotation

  Clip jump = gait.clip;
  glm::quat& q = jump.rotations[20 * joints + 4];
  q = glm::normalize(q * glm::angleAxis(1.0f, glm::vec3(1, 0, 0)));
  const ContinuityReport jr = MeasureContinuity(gait.skeleton, jump);
  EXPECT_GT(jr.max_step_rad, 0.9);
  EXPECT_EQ(jr.max_step_joint, 4);
  EXPECT_TRUE(jr.max_step_frame == 20 || jr.max_step_frame == 21);

  Clip bad = gait.clip;
  bad.root_positions[5].y = NAN;
  const ContinuityReport nr = MeasureContinuity(gait.skeleton, bad);
  EXPECT_FALSE(nr.finite);
  EXPECT_EQ(nr.first_non_finite, 5);
  auto quality = MeasureMotionQuality(gait.skeleton, bad);
  ASSERT_TRUE(quality.ok()) << quality.status().ToString();
  EXPECT_FALSE(quality->continuity.finite);
  EXPECT_NE(quality->note.find("frame 5"), std::string::npos) << quality->note;
}

TEST(ContinuityTest, ReportsJointLimitViolations) {
  auto gait = MakeGait(GaitSpec{});
  const int knee = gait.skeleton.FindJoint("LeftLeg");
  ASSERT_GE(knee, 0);
  // A range no knee angle of a walk is in (every axis held at 1 rad).
  gait.skeleton.joints[knee].limits =
      JointLimits{EulerOrder::kZXY, glm::vec3(1.0f), glm::vec3(1.0f)};
  const ContinuityReport report = MeasureContinuity(gait.skeleton, gait.clip);
  EXPECT_FALSE(report.limits.ok());
  ASSERT_FALSE(report.limits.listed.empty());
  EXPECT_EQ(report.limits.listed[0].joint, knee);
}

TEST(MotionQualityTest, MeasuresSkateAndContinuityTogether) {
  const auto gait = MakeGait(GaitSpec{});
  auto quality = MeasureMotionQuality(gait.skeleton, gait.clip);
  ASSERT_TRUE(quality.ok()) << quality.status().ToString();
  EXPECT_TRUE(quality->has_feet);
  EXPECT_GT(quality->skate.contacts, 6);
  EXPECT_TRUE(quality->continuity.finite);
  Clip wrong = gait.clip;
  wrong.joint_count = 2;
  EXPECT_FALSE(MeasureMotionQuality(gait.skeleton, wrong).ok());
}

TEST(TransitionSkateTest, SyntheticWalkToWalkAndWalkToRun) {
  GaitSpec walk;
  const auto a = MakeGait(walk);
  GaitSpec faster = walk;
  faster.speed = 1.7;
  faster.cadence = 125;
  faster.initial_heading = 0.8;
  const auto b = MakeGait(faster);
  ExpectTransitionSkateBound(a.skeleton, a.clip, b.clip, "synthetic walk->walk");
  GaitSpec run;
  run.run = true;
  run.speed = 3.0;
  run.cadence = 165;
  run.initial_heading = -0.5;
  const auto c = MakeGait(run);
  ExpectTransitionSkateBound(a.skeleton, a.clip, c.clip, "synthetic walk->run");
}

}  // namespace
}  // namespace motionkb
