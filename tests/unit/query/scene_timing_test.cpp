// Scene timing (query/scene_timing.h, docs/scene.md): what the library's cycles of a type reach,
// and each character's schedule (speeds from `speed`, from `arrive_at` shared in proportion to
// length within each stretch's range, or the typical speed; waits; start times; rounded
// corners; impossible timings named with their feasible range).
#include "query/scene_timing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "base/angles.h"
#include "db/clip_index.h"

namespace motionkb {
namespace {

MotionFacts Facts(float speed, float stride, float cadence, float turn) {
  MotionFacts f;
  f.speed = speed;
  f.stride = stride;
  f.cadence = cadence;
  f.turn_rate = turn;
  f.travel_heading = 0.0f;
  f.travel_direction = 0.0f;
  f.vertical_range = 0.05f;
  return f;
}

ClipIndex::ClipRecord Clip(int64_t id, const std::string& group, GaitClass gait,
                           std::map<std::string, std::string> tags = {}) {
  ClipIndex::ClipRecord r;
  r.id = id;
  r.name = group + std::to_string(id);
  r.group = group;
  r.tags = std::move(tags);
  r.frame_count = 301;
  r.duration = 10.0;
  r.gait = gait;
  r.analysed = true;
  r.facts = Facts(1.0f, 1.0f, 100.0f, 0.0f);
  return r;
}

ClipIndex::SegmentRecord Cycle(int64_t clip, int index, GaitClass gait, MotionFacts facts) {
  return {clip, index, index * 30, index * 30 + 30, 1.0, gait, facts};
}

// walk (two clips, one tagged style=happy), walk-back and run; a cycle without a speed.
ClipIndex TestIndex() {
  std::vector<ClipIndex::ClipRecord> clips = {
      Clip(1, "bandai/walk", GaitClass::kWalk),
      Clip(2, "bandai/walk", GaitClass::kWalk, {{"style", "happy"}}),
      Clip(3, "bandai/walk-back", GaitClass::kWalk), Clip(4, "bandai/run", GaitClass::kRun)};
  const std::vector<ClipIndex::SegmentRecord> cycles = {
      Cycle(1, 0, GaitClass::kWalk, Facts(1.0f, 1.2f, 100.0f, 0.1f)),
      Cycle(1, 1, GaitClass::kWalk, Facts(1.2f, 1.3f, 110.0f, -0.3f)),
      Cycle(1, 2, GaitClass::kWalk, Facts(kNoFact, 1.3f, 110.0f, 0.0f)),
      Cycle(2, 0, GaitClass::kWalk, Facts(1.5f, 1.6f, 112.0f, 0.2f)),
      Cycle(3, 0, GaitClass::kWalk, Facts(0.8f, 1.0f, 96.0f, 0.0f)),
      Cycle(4, 0, GaitClass::kRun, Facts(3.0f, 2.4f, 150.0f, 0.0f)),
      Cycle(4, 1, GaitClass::kRun, Facts(3.4f, 2.6f, 156.0f, 0.05f)),
  };
  return ClipIndex::Build(std::move(clips), cycles);
}

TEST(FindMotionRangeTest, SpansTheCyclesOfTheTypeOnly) {
  const ClipIndex index = TestIndex();
  auto walk = FindMotionRange(index, "walk", {});
  ASSERT_TRUE(walk.ok()) << walk.status().ToString();
  EXPECT_EQ(walk->motion, "walk");
  EXPECT_EQ(walk->cycles, 3u) << "not walk-back, not run, not the cycle without a speed";
  EXPECT_FLOAT_EQ(walk->min_speed, 1.0f);
  EXPECT_FLOAT_EQ(walk->max_speed, 1.5f);
  EXPECT_FLOAT_EQ(walk->typical_speed, 1.2f) << "the median cycle's";
  EXPECT_FLOAT_EQ(walk->min_step, 0.6f) << "a step is half a stride";
  EXPECT_FLOAT_EQ(walk->max_step, 0.8f);
  EXPECT_FLOAT_EQ(walk->min_cadence, 100.0f);
  EXPECT_FLOAT_EQ(walk->max_cadence, 112.0f);
  EXPECT_FLOAT_EQ(walk->max_turn_rate, 0.3f) << "the largest |turn rate|, either direction";

  auto run = FindMotionRange(index, "run", {});
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->cycles, 2u);
  EXPECT_FLOAT_EQ(run->min_speed, 3.0f);
  EXPECT_FLOAT_EQ(run->max_speed, 3.4f);
}

TEST(FindMotionRangeTest, AGroupOfWalksAndARunReportsTheWalks) {
  // "bandai" holds walk, walk-back and run: 4 walk cycles with a speed, 2 run cycles.
  auto all = FindMotionRange(TestIndex(), "bandai", {});
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  EXPECT_EQ(all->cycles, 4u);
  EXPECT_FLOAT_EQ(all->min_speed, 0.8f);
  EXPECT_FLOAT_EQ(all->max_speed, 1.5f) << "not up to the run's 3.4 m/s";
}

TEST(FindMotionRangeTest, AnAskedSpeedChoosesTheGaitClassThatReachesIt) {
  // The same mixed group: a stretch asking 3.2 m/s means its runs, 1.2 m/s its walks, and a
  // speed between the two ranges the class nearer to it.
  const ClipIndex index = TestIndex();
  auto run = FindMotionRange(index, "bandai", {}, 3.2);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->cycles, 2u);
  EXPECT_FLOAT_EQ(run->min_speed, 3.0f);
  EXPECT_FLOAT_EQ(run->max_speed, 3.4f);
  auto walk = FindMotionRange(index, "bandai", {}, 1.2);
  ASSERT_TRUE(walk.ok());
  EXPECT_FLOAT_EQ(walk->max_speed, 1.5f);
  auto nearer_run = FindMotionRange(index, "bandai", {}, 2.6);
  ASSERT_TRUE(nearer_run.ok());
  EXPECT_FLOAT_EQ(nearer_run->min_speed, 3.0f)
      << "2.6 m/s is 0.4 from the runs, 1.1 from the walks";
}

TEST(StretchSpeedHintTest, AnAskedSpeedOrTheMeanATimedSpanNeeds) {
  SceneCharacter ch;
  ch.name = "A";
  ch.start_time = 1.0;
  ch.path.resize(4);
  ch.path[0].to = {0, 4};
  ch.path[0].speed = 2.0;  // 2 s
  ch.path[1].to = {0, 10};
  ch.path[1].wait = 1.0;
  ch.path[2].to = {0, 16};
  ch.path[2].arrive_at = 10.0;  // 12 m untimed in 10 - 1 - 2 - 1 = 6 s
  ch.path[3].to = {0, 20};      // after the last timed point: nothing asked
  EXPECT_DOUBLE_EQ(*StretchSpeedHint(ch, 0), 2.0);
  ASSERT_TRUE(StretchSpeedHint(ch, 1).has_value());
  EXPECT_DOUBLE_EQ(*StretchSpeedHint(ch, 1), 2.0);
  EXPECT_DOUBLE_EQ(*StretchSpeedHint(ch, 2), 2.0);
  EXPECT_FALSE(StretchSpeedHint(ch, 3).has_value());
  EXPECT_FALSE(StretchSpeedHint(ch, 4).has_value()) << "no such stretch";
  ch.path[2].arrive_at = 3.5;  // no time left after the fixed stretch and the wait
  EXPECT_FALSE(StretchSpeedHint(ch, 1).has_value());
}

TEST(FindMotionRangeTest, TheTagFilterNarrowsTheCycles) {
  const ClipIndex index = TestIndex();
  auto happy = FindMotionRange(index, "walk", {{"style", std::string("happy")}});
  ASSERT_TRUE(happy.ok()) << happy.status().ToString();
  EXPECT_EQ(happy->cycles, 1u);
  EXPECT_FLOAT_EQ(happy->min_speed, 1.5f);
  EXPECT_FLOAT_EQ(happy->typical_speed, 1.5f);
}

TEST(FindMotionRangeTest, AnUnknownTypeOrTagIsNotFoundNamingTheNearestGroups) {
  const ClipIndex index = TestIndex();
  auto typo = FindMotionRange(index, "wlak", {});
  ASSERT_FALSE(typo.ok());
  EXPECT_EQ(typo.status().code(), StatusCode::kNotFound);
  EXPECT_NE(typo.status().message().find("'wlak'"), std::string::npos) << typo.status().message();
  EXPECT_NE(typo.status().message().find("walk"), std::string::npos) << typo.status().message();

  auto sad = FindMotionRange(index, "walk", {{"style", std::string("sad")}});
  ASSERT_FALSE(sad.ok());
  EXPECT_EQ(sad.status().code(), StatusCode::kNotFound);
  EXPECT_NE(sad.status().message().find("style=sad"), std::string::npos) << sad.status().message();
}

MotionRange Range(const std::string& motion, double lo, double typical, double hi,
                  double turn = 0.5) {
  MotionRange r;
  r.motion = motion;
  r.cycles = 3;
  r.min_speed = lo;
  r.typical_speed = typical;
  r.max_speed = hi;
  r.max_turn_rate = turn;
  return r;
}

SceneCharacter Walker(const std::string& name, std::vector<SceneStretch> path) {
  SceneCharacter c;
  c.name = name;
  c.path = std::move(path);
  return c;
}

SceneStretch To(double x, double z, const std::string& motion = "walk") {
  SceneStretch s;
  s.to = {x, z};
  s.motion = motion;
  return s;
}

Result<std::vector<CharacterSchedule>> ScheduleOne(const SceneCharacter& c,
                                                   std::vector<MotionRange> ranges) {
  Scene scene;
  scene.characters = {c};
  return ScheduleScene(scene, {ranges});
}

TEST(ScheduleSceneTest, AStretchTakesItsSpeedElseTheTypicalSpeedFromTheStartTime) {
  SceneCharacter a = Walker("A", {To(0, 4), To(0, 10)});
  a.start_time = 2.0;
  a.path[1].speed = 1.5;
  auto s = ScheduleOne(a, {Range("walk", 1.0, 1.25, 1.6), Range("walk", 1.0, 1.25, 1.6)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  ASSERT_EQ(c.stretches.size(), 2u);
  EXPECT_DOUBLE_EQ(c.start_moving, 2.0);
  EXPECT_DOUBLE_EQ(c.stretches[0].depart, 2.0);
  EXPECT_NEAR(c.stretches[0].speed, 1.25, 1e-12) << "the typical speed";
  EXPECT_NEAR(c.stretches[0].arrive, 2.0 + 4.0 / 1.25, 1e-9);
  EXPECT_NEAR(c.stretches[1].speed, 1.5, 1e-12);
  EXPECT_NEAR(c.stretches[1].arrive, 2.0 + 3.2 + 6.0 / 1.5, 1e-9);
  EXPECT_FALSE(c.stretches[0].stops);
  EXPECT_TRUE(c.stretches[1].stops) << "end = stop";
  EXPECT_EQ(ScheduledPosition(c, 0.0), glm::dvec2(0, 0)) << "the start pose is held";
  EXPECT_NEAR(ScheduledPosition(c, 3.0).y, 1.25, 1e-9);
  EXPECT_NEAR(ScheduledPosition(c, 100.0).y, 10.0, 1e-9);
}

TEST(ScheduleSceneTest, ArrivalTimesAreSharedInProportionToLength) {
  SceneCharacter a = Walker("A", {To(0, 3), To(0, 5)});
  a.path[1].arrive_at = 5.0;
  auto s = ScheduleOne(a, {Range("walk", 0.8, 1.3, 1.6), Range("walk", 0.8, 1.3, 1.6)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  EXPECT_NEAR(c.stretches[0].speed, 1.0, 1e-9);
  EXPECT_NEAR(c.stretches[1].speed, 1.0, 1e-9);
  EXPECT_NEAR(c.stretches[0].arrive, 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.stretches[1].arrive, 5.0);
}

TEST(ScheduleSceneTest, TheShareStaysWithinEachStretchsRange) {
  // walk 3 m then run 5 m in 4 s: at one speed neither fits, so the walk goes at its fastest
  // (1.4 m/s) and the run takes the rest.
  SceneCharacter a = Walker("A", {To(0, 3), To(0, 8, "run")});
  a.path[1].arrive_at = 4.0;
  auto s = ScheduleOne(a, {Range("walk", 1.0, 1.2, 1.4), Range("run", 2.5, 3.0, 3.5)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  EXPECT_NEAR(c.stretches[0].speed, 1.4, 1e-5);
  EXPECT_NEAR(c.stretches[1].speed, 5.0 / (4.0 - 3.0 / 1.4), 1e-5);
  EXPECT_DOUBLE_EQ(c.stretches[1].arrive, 4.0);
  EXPECT_NEAR(c.stretches[1].arrive - c.stretches[1].depart, 5.0 / c.stretches[1].speed, 1e-5);
}

TEST(ScheduleSceneTest, AWaitHoldsAtThePointAndCountsInTheNextTimedSpan) {
  SceneCharacter a = Walker("A", {To(0, 2), To(0, 4)});
  a.path[0].wait = 1.5;
  a.path[1].arrive_at = 5.5;  // 4 m in 4 s of walking
  auto s = ScheduleOne(a, {Range("walk", 0.8, 1.3, 1.6), Range("walk", 0.8, 1.3, 1.6)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  EXPECT_TRUE(c.stretches[0].stops);
  EXPECT_NEAR(c.stretches[0].arrive, 2.0, 1e-9);
  EXPECT_NEAR(c.stretches[0].leave, 3.5, 1e-9);
  EXPECT_NEAR(c.stretches[1].depart, 3.5, 1e-9);
  EXPECT_NEAR(c.stretches[1].speed, 1.0, 1e-9);
  EXPECT_EQ(ScheduledPosition(c, 2.7), glm::dvec2(0, 2)) << "waiting at the point";
  EXPECT_DOUBLE_EQ(c.stretches[0].cut, 0.0) << "it stops there: no corner is cut";
}

TEST(ScheduleSceneTest, AnImpossibleTimingNamesTheCharacterWaypointTimeAndRange) {
  SceneCharacter a = Walker("A", {To(0, 3), To(0, 6)});
  a.path[1].arrive_at = 3.0;
  auto s = ScheduleOne(a, {Range("walk", 0.76, 1.0, 1.3), Range("walk", 0.76, 1.0, 1.3)});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.status().message(),
            "A: waypoint 1 asked at 3.0 s; walk reaches it between 4.6 s and 7.9 s");
}

TEST(ScheduleSceneTest, TooLateWaitsWhereItStandsElseIsAnError) {
  // From the start (standing): it waits there, then walks at its slowest.
  SceneCharacter a = Walker("A", {To(0, 3)});
  a.path[0].arrive_at = 10.0;
  auto s = ScheduleOne(a, {Range("walk", 1.0, 1.2, 1.5)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR((*s)[0].start_moving, 7.0, 1e-9);
  EXPECT_NEAR((*s)[0].stretches[0].speed, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ((*s)[0].stretches[0].arrive, 10.0);
  EXPECT_FALSE((*s)[0].adjustments.empty());

  // Passing waypoint 0 without stopping, it cannot be slow enough for waypoint 1.
  SceneCharacter b = Walker("B", {To(0, 3), To(0, 6)});
  b.path[0].arrive_at = 3.0;
  b.path[1].arrive_at = 20.0;
  auto late = ScheduleOne(b, {Range("walk", 0.76, 1.0, 1.3), Range("walk", 0.76, 1.0, 1.3)});
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.status().message(),
            "B: waypoint 1 asked at 20.0 s; walk reaches it between 5.3 s and 6.9 s");
}

TEST(ScheduleSceneTest, TheExtraWaitGoesToTheLatestPointWhereItStands) {
  // Start and waypoint 0 (a 1 s wait) are both rest points before waypoint 2: it waits at
  // waypoint 0, the later, after walking there at its slowest.
  SceneCharacter a = Walker("A", {To(0, 2), To(0, 4), To(0, 6)});
  a.path[0].wait = 1.0;
  a.path[2].arrive_at = 20.0;
  auto s = ScheduleOne(a, std::vector<MotionRange>(3, Range("walk", 1.0, 1.2, 1.5)));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  EXPECT_DOUBLE_EQ(c.start_moving, 0.0);
  EXPECT_NEAR(c.stretches[0].arrive, 2.0, 1e-9) << "at the slowest walk";
  EXPECT_NEAR(c.stretches[0].leave, 20.0 - 4.0, 1e-9) << "1 s asked + 13 s to be on time";
  EXPECT_NEAR(c.stretches[1].speed, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.stretches[2].arrive, 20.0);
  EXPECT_FALSE(c.stretches[1].stops);
}

TEST(ScheduleSceneTest, AFixedSpeedOutsideTheRangeIsAnError) {
  SceneCharacter a = Walker("A", {To(0, 3, "run")});
  a.path[0].speed = 5.0;
  auto s = ScheduleOne(a, {Range("run", 2.5, 3.0, 3.5)});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.status().message(), "A: stretch 0 asks 5.00 m/s; run reaches 2.50 to 3.50 m/s");
}

TEST(ScheduleSceneTest, ASharpCornerIsRoundedCuttingAtMostThirtyCentimetres) {
  SceneCharacter a = Walker("A", {To(0, 4), To(4, 4)});
  auto s = ScheduleOne(a, {Range("walk", 1.0, 1.2, 1.5, 0.5), Range("walk", 1.0, 1.2, 1.5, 0.5)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& c = (*s)[0];
  // At 1.2 m/s and 0.5 rad/s the arc would pass 0.99 m from the corner: tightened to 0.3 m.
  EXPECT_NEAR(c.stretches[0].cut, 0.3, 1e-9);
  const double r = c.stretches[0].corner_radius;
  EXPECT_NEAR(r * (std::sqrt(2.0) - 1.0), 0.3, 1e-9);
  const glm::dvec2 at_corner = ScheduledPosition(c, c.stretches[0].arrive);
  EXPECT_NEAR(glm::length(at_corner - glm::dvec2(0, 4)), 0.3, 0.002) << "the arc's middle";
  EXPECT_NEAR(c.stretches[0].length + c.stretches[1].length, c.route_distance.back(), 1e-9);
  EXPECT_NEAR(c.route_distance.back(), 8.0 - 2.0 * r + r * kPi / 2.0, 0.002);
  // Every route point within 0.3 m of the drawn L.
  for (const glm::dvec2& p : c.route) {
    const double off = std::min(std::abs(p.x), std::abs(p.y - 4.0));
    EXPECT_LE(off, 0.3 + 1e-9);
  }

  // A timed corner is cut at most 0.1 m (the judge asks the closest approach within 0.15 m).
  a.path[0].arrive_at = 3.5;
  auto timed =
      ScheduleOne(a, {Range("walk", 1.0, 1.2, 1.5, 0.5), Range("walk", 1.0, 1.2, 1.5, 0.5)});
  ASSERT_TRUE(timed.ok()) << timed.status().ToString();
  EXPECT_NEAR((*timed)[0].stretches[0].cut, 0.1, 1e-9);
  EXPECT_NEAR(glm::length(ScheduledPosition((*timed)[0], 3.5) - glm::dvec2(0, 4)), 0.1, 0.002);
}

TEST(ScheduleSceneTest, AGentleCornerTakesTheLibrarysTurnRate) {
  // 20 deg at 1.2 m/s with 0.5 rad/s: radius 2.4 m, passing 2.4 (1 / cos 10 deg - 1) = 3.7 cm.
  SceneCharacter a =
      Walker("A", {To(0, 4), To(4 * std::sin(20 * kDeg), 4 + 4 * std::cos(20 * kDeg))});
  auto s = ScheduleOne(a, {Range("walk", 1.0, 1.2, 1.5, 0.5), Range("walk", 1.0, 1.2, 1.5, 0.5)});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR((*s)[0].stretches[0].corner_radius, 2.4, 1e-9);
  EXPECT_NEAR((*s)[0].stretches[0].cut, 2.4 * (1.0 / std::cos(10 * kDeg) - 1.0), 1e-9);
}

TEST(ScheduleSceneTest, TheSameSceneGivesTheSameSchedule) {
  Scene scene;
  for (int k = 0; k < 3; ++k) {
    SceneCharacter c =
        Walker(std::string(1, static_cast<char>('A' + k)), {To(k, 3), To(k + 2, 5), To(k - 1, 9)});
    c.start_time = 0.5 * k;
    c.path[1].arrive_at = 6.0 + k;
    scene.characters.push_back(c);
  }
  const std::vector<MotionRange> ranges(3, Range("walk", 0.8, 1.2, 1.6));
  auto one = ScheduleScene(scene, {ranges, ranges, ranges});
  auto two = ScheduleScene(scene, {ranges, ranges, ranges});
  ASSERT_TRUE(one.ok() && two.ok());
  for (size_t c = 0; c < 3; ++c) {
    ASSERT_EQ((*one)[c].route.size(), (*two)[c].route.size());
    for (size_t i = 0; i < (*one)[c].route.size(); ++i)
      EXPECT_EQ((*one)[c].route[i], (*two)[c].route[i]);
    for (size_t s = 0; s < 3; ++s) {
      EXPECT_EQ((*one)[c].stretches[s].arrive, (*two)[c].stretches[s].arrive);
      EXPECT_EQ((*one)[c].stretches[s].speed, (*two)[c].stretches[s].speed);
    }
  }
}

TEST(ScheduleSceneTest, RangesMustMatchTheStretches) {
  Scene scene;
  scene.characters = {Walker("A", {To(0, 3), To(0, 6)})};
  auto s = ScheduleScene(scene, {{Range("walk", 1.0, 1.2, 1.4)}});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  // An empty range (no speed) would give infinite times.
  auto empty = ScheduleScene(scene, {{Range("walk", 1.0, 1.2, 1.4), Range("walk", 0, 0, 0)}});
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("A: stretch 1: the range of 'walk'"), std::string::npos)
      << empty.status().message();
}

}  // namespace
}  // namespace motionkb
