// The viewer measures of query/motion_quality.h (facing against travel, per-joint rotation
// steps, a result against its sources) on synthetic gaits whose truth is known, and on a clip
// with the pelvis snap of issue 11 item 1 written into it: the measures must see it and the
// comparison must warn.

#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <vector>

#include "query/motion_quality.h"
#include "tests/support/clip_variants.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

using testing::GaitSpec;
using testing::MakeGait;
using testing::SyntheticGait;

FacingTravelReport Facing(const SyntheticGait& g) {
  auto r = MeasureFacingTravel(g.skeleton, g.clip, DetectFeet(g.skeleton));
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : FacingTravelReport{};
}

TEST(FacingTravelTest, FollowsTheTravelDirectionOfTheTruth) {
  // Pelvis yaw 0.07 rad oscillates about the facing; the medians sit within a few degrees of
  // the travel direction asked for, whatever the initial heading.
  struct Case {
    double travel, heading;
  };
  for (const Case c : {Case{0.0, 0.0}, Case{std::numbers::pi, 0.0}, Case{std::numbers::pi / 2, 1.0},
                       Case{-std::numbers::pi / 2, -2.5}, Case{0.0, 2.2}}) {
    GaitSpec spec;
    spec.travel_direction = c.travel;
    spec.initial_heading = c.heading;
    spec.speed = 1.0;
    const FacingTravelReport r = Facing(MakeGait(spec));
    EXPECT_GT(r.frames, 150) << "travel " << c.travel;
    EXPECT_NEAR(r.median_rad, std::abs(c.travel), 5.0 * kDeg) << "travel " << c.travel;
    EXPECT_LT(r.max_rad - r.median_rad, 10.0 * kDeg) << "travel " << c.travel;
    EXPECT_LT(r.max_facing_step_rad, 3.0 * kDeg) << "travel " << c.travel;
  }
}

TEST(FacingTravelTest, StandingHasNoTravelDirection) {
  const SyntheticGait stand = testing::MakeStanding(3.0);
  const FacingTravelReport r = Facing(stand);
  EXPECT_EQ(r.frames, 0);
  EXPECT_EQ(r.max_frame, -1);
}

TEST(FacingTravelTest, WithoutFeetItSaysSo) {
  SyntheticGait g = MakeGait(GaitSpec{});
  SkeletonFeet none;
  none.note = "no feet here";
  auto r = MeasureFacingTravel(g.skeleton, g.clip, none);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no feet here"), std::string::npos);
}

// The snap of issue 11 item 1: the hips turned 160 degrees for a few frames of every cycle.
SyntheticGait Snapped(const SyntheticGait& g, int first, int frames, int every) {
  SyntheticGait out = g;
  const glm::quat snap = glm::angleAxis(static_cast<float>(160.0 * kDeg), glm::vec3(0, 1, 0));
  const int joints = g.clip.joint_count;
  for (int start = first; start < g.clip.frame_count(); start += every) {
    for (int f = start; f < std::min(start + frames, g.clip.frame_count()); ++f) {
      glm::quat& q = out.clip.rotations[static_cast<size_t>(f) * joints];  // Hips, joint 0
      q = glm::normalize(snap * q);
    }
  }
  return out;
}

TEST(FacingTravelTest, ASnapOfTheHipsIsSeenAndWarnedAbout) {
  const SyntheticGait walk = MakeGait(GaitSpec{});
  const SyntheticGait bad = Snapped(walk, 20, 3, 33);  // 3 frames of every 33 (a cycle)
  const FacingTravelReport r = Facing(bad);
  EXPECT_GT(r.max_rad, 150.0 * kDeg);
  EXPECT_GT(r.p95_rad, 150.0 * kDeg);    // about 9% of the frames
  EXPECT_LT(r.median_rad, 10.0 * kDeg);  // the median alone would not see it
  EXPECT_GT(r.max_facing_step_rad, 150.0 * kDeg);
  EXPECT_GE(r.max_facing_step_frame, 20);

  const SkeletonFeet feet = DetectFeet(walk.skeleton);
  auto source = MeasureBodyMotion(walk.skeleton, walk.clip, feet);
  auto result = MeasureBodyMotion(bad.skeleton, bad.clip, feet);
  ASSERT_TRUE(source.ok() && result.ok());
  EXPECT_GT(result->joint_steps[0], 150.0 * kDeg);
  EXPECT_LT(source->joint_steps[0], 5.0 * kDeg);
  const std::vector<BodyMotion> sources = {*source};
  const std::vector<double> weights = {1.0};
  auto judged = CompareToSources(walk.skeleton, *result, sources, weights);
  ASSERT_TRUE(judged.ok());
  EXPECT_TRUE(judged->worse());
  ASSERT_EQ(judged->warnings.size(), 3u);  // p95 facing, facing step, joint step
  EXPECT_NE(judged->warnings[0].find("off its path"), std::string::npos) << judged->warnings[0];
  EXPECT_NE(judged->warnings[1].find("in one frame"), std::string::npos) << judged->warnings[1];
  EXPECT_NE(judged->warnings[2].find("Hips"), std::string::npos) << judged->warnings[2];
  EXPECT_EQ(judged->worst_joint, 0);
  EXPECT_GT(judged->worst_joint_excess_rad, 140.0 * kDeg);

  // The same clip against itself is as good as its source.
  auto same = CompareToSources(walk.skeleton, *source, sources, weights);
  ASSERT_TRUE(same.ok());
  EXPECT_FALSE(same->worse()) << same->warnings.front();
}

TEST(FacingTravelTest, ABodyFacingAwayFromItsPathIsWarnedAbout) {
  // A forward walk judged against backward-walking sources: facing 180 degrees further off.
  GaitSpec spec;
  const SyntheticGait forward = MakeGait(spec);
  spec.travel_direction = std::numbers::pi;
  const SyntheticGait backward = MakeGait(spec);
  const SkeletonFeet feet = DetectFeet(forward.skeleton);
  auto f = MeasureBodyMotion(forward.skeleton, forward.clip, feet);
  auto b = MeasureBodyMotion(backward.skeleton, backward.clip, feet);
  ASSERT_TRUE(f.ok() && b.ok());
  const std::vector<double> weights = {1.0};
  auto judged = CompareToSources(forward.skeleton, *b, std::vector<BodyMotion>{*f}, weights);
  ASSERT_TRUE(judged.ok());
  ASSERT_FALSE(judged->warnings.empty());
  EXPECT_NE(judged->warnings[0].find("(median)"), std::string::npos) << judged->warnings[0];
  // And the other way round: sources facing away, a result that does too, is fine.
  auto fine = CompareToSources(forward.skeleton, *b, std::vector<BodyMotion>{*b}, weights);
  ASSERT_TRUE(fine.ok());
  EXPECT_FALSE(fine->worse());
}

TEST(FacingTravelTest, StepsAreComparedAtTheResultsFrameRate) {
  // A 60 fps source steps half as far per frame as the same motion at 30 fps.
  GaitSpec spec;
  const SyntheticGait at30 = MakeGait(spec);
  spec.fps = 60.0;
  const SyntheticGait at60 = MakeGait(spec);
  const SkeletonFeet feet = DetectFeet(at30.skeleton);
  auto a = MeasureBodyMotion(at30.skeleton, at30.clip, feet);
  auto b = MeasureBodyMotion(at60.skeleton, at60.clip, feet);
  ASSERT_TRUE(a.ok() && b.ok());
  auto judged =
      CompareToSources(at30.skeleton, *a, std::vector<BodyMotion>{*b}, std::vector<double>{1.0});
  ASSERT_TRUE(judged.ok());
  EXPECT_NEAR(judged->sources_joint_steps[0], a->joint_steps[0], 0.1 * a->joint_steps[0]);
  EXPECT_FALSE(judged->worse());
}

TEST(FacingTravelTest, BadComparisonsAreRefused) {
  const SyntheticGait walk = MakeGait(GaitSpec{});
  auto m = MeasureBodyMotion(walk.skeleton, walk.clip, DetectFeet(walk.skeleton));
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(CompareToSources(walk.skeleton, *m, {}, {}).ok());
  const std::vector<BodyMotion> one = {*m};
  EXPECT_FALSE(CompareToSources(walk.skeleton, *m, one, std::vector<double>{}).ok());
  EXPECT_FALSE(CompareToSources(walk.skeleton, *m, one, std::vector<double>{0.0}).ok());
  BodyMotion other = *m;
  other.joint_steps.pop_back();
  EXPECT_FALSE(
      CompareToSources(walk.skeleton, *m, std::vector<BodyMotion>{other}, std::vector<double>{1.0})
          .ok());
}

}  // namespace
}  // namespace motionkb
