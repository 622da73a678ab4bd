// Step control (query/step_control.h): whole steps over a distance, on synthetic gaits.

#include "query/step_control.h"

#include <gtest/gtest.h>

#include <cmath>

#include "motion/clip_analysis.h"
#include "motion/forward_kinematics.h"
#include "query/motion_quality.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

struct Source {
  testing::SyntheticGait gait;
  SkeletonFeet feet;
  ClipAnalysis analysis;
  PreparedCycle cycle;
};

std::unique_ptr<Source> MakeSource(const testing::GaitSpec& spec) {
  auto s = std::make_unique<Source>();
  s->gait = testing::MakeGait(spec);
  s->feet = DetectFeet(s->gait.skeleton);
  EXPECT_TRUE(AnalyzeClip(s->gait.skeleton, s->gait.clip, s->feet, {}, &s->analysis).ok());
  auto p = PrepareCycle(CycleSource{&s->gait.clip, &s->gait.skeleton, &s->analysis,
                                    static_cast<int>(s->analysis.cycles.size()) / 2, s->feet});
  EXPECT_TRUE(p.ok()) << p.status().message();
  if (p.ok()) s->cycle = std::move(p).value();
  return s;
}

// Pelvis floor distance between the first and last frame, measured here with FK.
double Travelled(const Source& s, const Clip& clip) {
  std::vector<JointTransform> a(clip.joint_count), b(clip.joint_count);
  EXPECT_TRUE(ComputeWorldPose(s.gait.skeleton, clip, 0, a).ok());
  EXPECT_TRUE(ComputeWorldPose(s.gait.skeleton, clip, clip.frame_count() - 1, b).ok());
  const glm::vec3 d = b[s.feet.pelvis].position - a[s.feet.pelvis].position;
  return std::hypot(d.x, d.z);
}

TEST(FitSteps, ChoosesWholeStepsAndEndsWithinTwoCentimetres) {
  const auto s = MakeSource(testing::GaitSpec{});
  const double cycle_step = s->cycle.stride / 2.0;
  for (double distance : {2.0, 3.7, 5.0, 8.3}) {
    StepRequest request;
    request.distance = distance;
    auto r = FitSteps(s->cycle, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_EQ(r->steps, static_cast<int>(std::lround(distance / cycle_step))) << distance;
    EXPECT_NEAR(r->step_length * r->steps, distance, 1e-9);
    EXPECT_LE(std::abs(Travelled(*s, r->clip) - distance), 0.02) << distance;
    ClipAnalysis a;
    ASSERT_TRUE(AnalyzeClip(s->gait.skeleton, r->clip, s->feet, {}, &a).ok());
    EXPECT_EQ(a.step_count, r->steps) << "distance " << distance << ": " << ContactsText(a);
    EXPECT_TRUE(r->clip.Validate(s->gait.skeleton).ok());
    EXPECT_GE(MinConsecutiveDot(r->clip), 0.0f);
    auto skate = MeasureFootSkate(s->gait.skeleton, r->clip, s->feet, a);
    ASSERT_TRUE(skate.ok());
    EXPECT_LE(skate->mean_cm, 1.0) << distance;  // the source does not skate
  }
}

TEST(FitSteps, GivenStepCountScalesTheStride) {
  const auto s = MakeSource(testing::GaitSpec{});
  StepRequest request;
  request.distance = 4.0;
  request.steps = 7;
  request.min_step = 0.5;  // 0.571 m lies below the default range (the cycle's 0.715 m -20%)
  auto r = FitSteps(s->cycle, request);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->steps, 7);
  EXPECT_NEAR(r->step_length, 4.0 / 7.0, 1e-12);
  EXPECT_LE(r->end_error, 0.02);
  EXPECT_LE(std::abs(Travelled(*s, r->clip) - 4.0), 0.02);
  ClipAnalysis a;
  ASSERT_TRUE(AnalyzeClip(s->gait.skeleton, r->clip, s->feet, {}, &a).ok());
  EXPECT_EQ(a.step_count, 7) << ContactsText(a);
  // The pelvis covers the distance at the stride it was given: a stride scale about
  // step_length / the cycle's step.
  EXPECT_NEAR(r->travel_scale, r->step_length / r->cycle_step, 0.05);
}

TEST(FitSteps, TurningCycleAndRun) {
  testing::GaitSpec curve;
  curve.turn_rate = 0.3;
  testing::GaitSpec run;
  run.run = true;
  run.speed = 3.2;
  run.cadence = 165.0;
  for (const testing::GaitSpec& spec : {curve, run}) {
    const auto s = MakeSource(spec);
    StepRequest request;
    request.distance = 6.0;
    auto r = FitSteps(s->cycle, request);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_LE(std::abs(Travelled(*s, r->clip) - 6.0), 0.02) << (spec.run ? "run" : "curve");
  }
}

TEST(FitSteps, RefusesBadInput) {
  const auto s = MakeSource(testing::GaitSpec{});
  StepRequest request;
  request.distance = 0.0;
  EXPECT_FALSE(FitSteps(s->cycle, request).ok());
  request.distance = 1.0;
  request.steps = -2;
  EXPECT_FALSE(FitSteps(s->cycle, request).ok());
  request.steps = 0;
  request.min_step = 0.8;
  request.max_step = 0.9;  // 1.0 m holds no whole number of 0.8..0.9 m steps
  auto impossible = FitSteps(s->cycle, request);
  ASSERT_FALSE(impossible.ok());
  EXPECT_NE(impossible.status().message().find("0.80..0.90 m"), std::string::npos)
      << impossible.status().message();
  request.min_step = 0.9;
  request.max_step = 0.8;
  EXPECT_NE(FitSteps(s->cycle, request).status().message().find("is empty"), std::string::npos);
}

}  // namespace
}  // namespace motionkb
