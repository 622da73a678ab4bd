// The outside judge's measures of a plan (query/scene_measures.h, docs/scene.md "Measures"),
// on generated clips whose pelvis follows a known path: deviation of the smoothed pelvis (away
// from sharp corners and the ends), closest approach per waypoint and its time, at rest at the
// end, and the closest approach of pairs. Each measure is also shown failing by a known amount.
#include "query/scene_measures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/support/clip_variants.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using testing::MakeGait;
using testing::MakeStanding;

// A standing humanoid whose pelvis (joint 0) is carried along `track` (one floor point per
// frame at 30 fps): the truth is the track itself.
CharacterPlan Carried(const std::string& name, const std::vector<glm::dvec2>& track) {
  auto gait = MakeStanding((track.size() - 1) / 30.0);
  CharacterPlan plan;
  plan.name = name;
  plan.skeleton = gait.skeleton;
  plan.clip = gait.clip;
  EXPECT_EQ(plan.clip.frame_count(), static_cast<int>(track.size()));
  for (size_t f = 0; f < track.size(); ++f) {
    plan.clip.root_positions[f].x = static_cast<float>(track[f].x);
    plan.clip.root_positions[f].z = static_cast<float>(track[f].y);
  }
  return plan;
}

// At 1 m/s through `points`, after holding the first `hold_before` s and the last `hold_after` s.
std::vector<glm::dvec2> Walk(const std::vector<glm::dvec2>& points, double hold_before,
                             double hold_after) {
  std::vector<glm::dvec2> track;
  for (int f = 0; f < std::lround(hold_before * 30); ++f) track.push_back(points[0]);
  double total = 0.0;
  for (size_t i = 1; i < points.size(); ++i) total += glm::length(points[i] - points[i - 1]);
  for (int k = 0; k <= std::lround(total * 30.0); ++k) {
    double left = std::min(k / 30.0, total);
    size_t i = 1;
    while (i + 1 < points.size() && left > glm::length(points[i] - points[i - 1])) {
      left -= glm::length(points[i] - points[i - 1]);
      ++i;
    }
    const glm::dvec2 d = points[i] - points[i - 1];
    track.push_back(points[i - 1] + std::min(1.0, left / glm::length(d)) * d);
  }
  for (int f = 0; f < std::lround(hold_after * 30); ++f) track.push_back(points.back());
  return track;
}

SceneCharacter Drawn(const std::vector<glm::dvec2>& points) {
  SceneCharacter c;
  c.name = "A";
  c.start_position = points[0];
  for (size_t i = 1; i < points.size(); ++i) {
    SceneStretch s;
    s.to = points[i];
    s.motion = "walk";
    c.path.push_back(s);
  }
  return c;
}

TEST(PelvisFloorTrackTest, FollowsThePelvisNotAStaticRoot) {
  const auto gait = MakeGait({});
  auto track = PelvisFloorTrack(gait.skeleton, gait.clip);
  ASSERT_TRUE(track.ok()) << track.status().ToString();
  ASSERT_EQ(track->size(), static_cast<size_t>(gait.clip.frame_count()));
  EXPECT_NEAR(track->back().y - track->front().y, gait.speed * gait.clip.duration_seconds(), 0.05);

  const auto rooted = testing::WithStaticRoot(gait.skeleton, gait.clip);
  auto carried = PelvisFloorTrack(rooted.skeleton, rooted.clip);
  ASSERT_TRUE(carried.ok()) << carried.status().ToString();
  ASSERT_EQ(carried->size(), track->size());
  for (size_t f = 0; f < track->size(); ++f) {
    EXPECT_NEAR(glm::length((*carried)[f] - (*track)[f]), 0.0, 1e-4) << f;
  }
}

TEST(PelvisFloorTrackTest, AClipThatDoesNotFitTheSkeletonIsAnError) {
  auto gait = MakeGait({});
  gait.clip.joint_count += 1;
  EXPECT_FALSE(PelvisFloorTrack(gait.skeleton, gait.clip).ok());
}

TEST(MeasureCharacterTest, AStraightWalkDeviatesLessThanItsSwayAndAnOffsetLineByTheOffset) {
  testing::GaitSpec spec;
  spec.seconds = 8.0;
  const auto gait = MakeGait(spec);
  CharacterPlan plan;
  plan.skeleton = gait.skeleton;
  plan.clip = gait.clip;
  auto track = PelvisFloorTrack(gait.skeleton, gait.clip);
  ASSERT_TRUE(track.ok());
  const double z0 = track->front().y, z1 = track->back().y;
  ASSERT_GT(z1 - z0, 9.0);
  ASSERT_TRUE(MeasureCharacter(Drawn({{0, z0}, {0, z1}}), 30.0, &plan).ok());
  EXPECT_LT(plan.mean_deviation, 0.01) << "the 2.5 cm sway averages out over 1 s";
  EXPECT_LT(plan.max_deviation, 0.015);

  // The same frames judged against a line drawn 12 cm to the side: off by 12 cm, which the
  // issue's bar (mean <= 5 cm) fails.
  ASSERT_TRUE(MeasureCharacter(Drawn({{0.12, z0}, {0.12, z1}}), 30.0, &plan).ok());
  EXPECT_NEAR(plan.mean_deviation, 0.12, 0.01);
  EXPECT_NEAR(plan.max_deviation, 0.12, 0.015);
  EXPECT_GT(plan.mean_deviation, 0.05);
}

TEST(MeasureCharacterTest, SharpCornersAndTheEndsAreLeftOutOfTheDeviation) {
  // An exact L: the 1 s average cuts the corner by ~0.1 m, but within 1 m of it; the ends are
  // held (the average shrinks there) but within 0.7 m of them.
  const std::vector<glm::dvec2> l = {{0, 0}, {0, 5}, {5, 5}};
  CharacterPlan plan = Carried("A", Walk(l, 1.0, 1.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(l), 30.0, &plan).ok());
  EXPECT_LT(plan.max_deviation, 1e-5);

  // A 20 deg bend is not sharp: its cut counts.
  const std::vector<glm::dvec2> bend = {
      {0, 0}, {0, 5}, {5 * std::sin(0.35), 5 + 5 * std::cos(0.35)}};
  CharacterPlan corner = Carried("A", Walk(bend, 0.0, 0.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(bend), 30.0, &corner).ok());
  EXPECT_GT(corner.max_deviation, 0.005);

  // The second leg walked 10 cm outside the drawn one.
  CharacterPlan outside = Carried("A", Walk({{0, 0}, {0, 5.1}, {5, 5.1}}, 1.0, 1.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(l), 30.0, &outside).ok());
  EXPECT_NEAR(outside.max_deviation, 0.1, 1e-4);
}

TEST(MeasureCharacterTest, WaypointsAreTheRawPelvissClosestApproachInOrder) {
  // Holds 1 s, then 1 m/s: (0, 5) at 6 s, (5, 5) at 11 s; the drawn waypoint 0 is 0.3 m off.
  const std::vector<glm::dvec2> walked = {{0, 0}, {0, 5}, {5, 5}, {5, 0}};
  SceneCharacter drawn = Drawn({{0, 0}, {-0.3, 5}, {5, 5}, {5, 0}});
  drawn.path[1].arrive_at = 11.0;
  CharacterPlan plan = Carried("A", Walk(walked, 1.0, 1.0));
  ASSERT_TRUE(MeasureCharacter(drawn, 30.0, &plan).ok());
  ASSERT_EQ(plan.waypoints.size(), 3u);
  EXPECT_NEAR(plan.waypoints[0].closest_distance, 0.3, 1e-5);
  EXPECT_NEAR(plan.waypoints[0].achieved_time, 6.0, 1.0 / 30);
  EXPECT_DOUBLE_EQ(plan.waypoints[0].asked_time, -1.0);
  EXPECT_NEAR(plan.waypoints[1].closest_distance, 0.0, 1e-5);
  EXPECT_NEAR(plan.waypoints[1].achieved_time, 11.0, 1.0 / 30);
  EXPECT_DOUBLE_EQ(plan.waypoints[1].asked_time, 11.0);
  EXPECT_NEAR(plan.waypoints[2].achieved_time, 16.0, 1.0 / 30);
}

TEST(MeasureCharacterTest, StoppedMeansAtRestOnTheLastPoint) {
  const std::vector<glm::dvec2> line = {{0, 0}, {0, 4}};
  CharacterPlan rest = Carried("A", Walk(line, 0.0, 1.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(line), 30.0, &rest).ok());
  EXPECT_TRUE(rest.stopped);

  CharacterPlan moving = Carried("A", Walk(line, 1.0, 0.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(line), 30.0, &moving).ok());
  EXPECT_FALSE(moving.stopped) << "still walking over the last 0.5 s";

  CharacterPlan short_of = Carried("A", Walk({{0, 0}, {0, 3.7}}, 0.0, 1.0));
  ASSERT_TRUE(MeasureCharacter(Drawn(line), 30.0, &short_of).ok());
  EXPECT_FALSE(short_of.stopped) << "at rest 0.3 m before the point";
}

TEST(MeasureCharacterTest, TheClipMustBeAtTheScenesRate) {
  CharacterPlan plan = Carried("A", Walk({{0, 0}, {0, 2}}, 0.0, 0.0));
  EXPECT_EQ(MeasureCharacter(Drawn({{0, 0}, {0, 2}}), 24.0, &plan).code(),
            StatusCode::kInvalidArgument);
}

TEST(MeasurePairsTest, TheClosestApproachAndWhen) {
  // A along x from (-5, 0) at once, B along z from (0, -5) a second later: closest at 5.5 s,
  // sqrt(0.5) m apart. C ends early and stays where it ended, at (0, 2).
  std::vector<CharacterPlan> plans = {Carried("A", Walk({{-5, 0}, {5, 0}}, 0.0, 1.0)),
                                      Carried("B", Walk({{0, -5}, {0, 5}}, 1.0, 0.0)),
                                      Carried("C", Walk({{0, 2}, {0, 2.1}}, 0.0, 0.0))};
  auto pairs = MeasurePairs(plans, 30.0);
  ASSERT_TRUE(pairs.ok()) << pairs.status().ToString();
  ASSERT_EQ(pairs->size(), 3u);
  EXPECT_EQ((*pairs)[0].a, "A");
  EXPECT_EQ((*pairs)[0].b, "B");
  EXPECT_NEAR((*pairs)[0].closest, std::sqrt(0.5), 1e-4);
  EXPECT_NEAR((*pairs)[0].time, 5.5, 1e-9);
  EXPECT_EQ((*pairs)[2].a, "B");
  EXPECT_EQ((*pairs)[2].b, "C");
  EXPECT_NEAR((*pairs)[2].closest, 0.0, 0.02) << "B walks through where C stands";
  EXPECT_NEAR((*pairs)[2].time, 8.1, 0.05);
}

}  // namespace
}  // namespace motionkb
