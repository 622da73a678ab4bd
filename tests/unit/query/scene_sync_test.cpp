// The synchronization controller (query/scene_timing.h, docs/scene.md "How conflicts are
// solved"): arrive_together within a frame, start_after, meet, and crossings where the lower
// priority yields (delay, or a step aside) while the higher keeps its timing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "base/angles.h"
#include "query/scene_timing.h"

namespace motionkb {
namespace {

MotionRange Walk() {
  MotionRange r;
  r.motion = "walk";
  r.cycles = 3;
  r.min_speed = 0.8;
  r.typical_speed = 1.2;
  r.max_speed = 1.6;
  r.max_turn_rate = 0.5;
  return r;
}

SceneCharacter Walker(const std::string& name, glm::dvec2 from, std::vector<glm::dvec2> to,
                      int priority = 0) {
  SceneCharacter c;
  c.name = name;
  c.start_position = from;
  for (glm::dvec2 p : to) {
    SceneStretch s;
    s.to = p;
    s.motion = "walk";
    c.path.push_back(s);
  }
  c.priority = priority;
  return c;
}

std::vector<std::vector<MotionRange>> Ranges(const Scene& scene) {
  std::vector<std::vector<MotionRange>> ranges;
  for (const SceneCharacter& c : scene.characters) ranges.emplace_back(c.path.size(), Walk());
  return ranges;
}

Result<std::vector<CharacterSchedule>> Plan(const Scene& scene) {
  const auto ranges = Ranges(scene);
  auto schedules = ScheduleScene(scene, ranges);
  if (!schedules.ok()) return schedules.status();
  MOTIONKB_RETURN_IF_ERROR(SynchronizeSchedules(scene, ranges, &*schedules));
  return schedules;
}

// The closest two schedules come, sampled at the scene's fps over [0, until].
double Closest(const CharacterSchedule& a, const CharacterSchedule& b, double fps, double until) {
  double closest = INFINITY;
  for (int f = 0; f <= until * fps; ++f) {
    closest = std::min(closest,
                       glm::length(ScheduledPosition(a, f / fps) - ScheduledPosition(b, f / fps)));
  }
  return closest;
}

TEST(SynchronizeTest, ArriveTogetherTheLaterSetsTheTimeTheEarlierSlowsWithinItsRange) {
  Scene scene;
  scene.characters = {Walker("A", {0, 0}, {{0, 8}}), Walker("B", {3, 0}, {{3, 9}})};
  scene.sync = {ArriveTogether{{{"A", 0}, {"B", 0}}}};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const double a = (*s)[0].stretches[0].arrive, b = (*s)[1].stretches[0].arrive;
  EXPECT_NEAR(b, 9.0 / 1.2, 1e-9) << "the later keeps its time";
  EXPECT_LE(std::abs(a - b), 1.0 / scene.fps) << "spread within a frame";
  EXPECT_NEAR((*s)[0].stretches[0].speed, 8.0 / 7.5, 1e-6) << "slower, within 0.8..1.6 m/s";
  EXPECT_DOUBLE_EQ((*s)[0].start_moving, 0.0) << "no wait needed";
  ASSERT_FALSE((*s)[0].adjustments.empty());
  EXPECT_NE((*s)[0].adjustments.back().find("arrive_together"), std::string::npos);
  EXPECT_TRUE((*s)[1].adjustments.empty());
}

TEST(SynchronizeTest, ArriveTogetherFromFiveAndNineMetresWaitsBeforeTheLastStretch) {
  // 5 m in 7.5 s is slower than the slowest walk (0.8 m/s): it walks at 0.8 and waits the rest
  // at the point before the last stretch (here the start).
  Scene scene;
  scene.characters = {Walker("A", {0, 0}, {{0, 1}, {0, 5}}), Walker("B", {3, 0}, {{3, 9}})};
  scene.sync = {ArriveTogether{{{"A", 1}, {"B", 0}}}};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule& a = (*s)[0];
  EXPECT_LE(std::abs(a.stretches[1].arrive - (*s)[1].stretches[0].arrive), 1.0 / scene.fps);
  EXPECT_NEAR(a.stretches[1].speed, 0.8, 1e-6);
  EXPECT_GT(a.stretches[0].leave, a.stretches[0].arrive + 0.5) << "waits at waypoint 0";
  EXPECT_TRUE(a.stretches[0].stops);
  EXPECT_DOUBLE_EQ(a.stretches[0].cut, 0.0) << "a point where it waits is not rounded";
}

TEST(SynchronizeTest, StartAfterStartsWhenTheOtherReachesItsWaypoint) {
  Scene scene;
  scene.characters = {Walker("A", {0, 0}, {{0, 6}, {0, 9}}), Walker("B", {4, 0}, {{4, 5}})};
  scene.sync = {StartAfter{"B", {"A", 0}}};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR((*s)[1].start_moving, (*s)[0].stretches[0].arrive, 1e-9);
  EXPECT_NEAR((*s)[1].start_moving, 5.0, 1e-9);
  EXPECT_EQ(ScheduledPosition((*s)[1], 4.9), glm::dvec2(4, 0)) << "holds its start before";
  EXPECT_GT(ScheduledPosition((*s)[1], 5.5).y, 0.0);
}

TEST(SynchronizeTest, MeetEndsAtRestTheDistanceApartFacingEachOther) {
  Scene scene;
  scene.characters = {Walker("A", {-5, 0}, {{0, 0}}), Walker("B", {4, 1}, {{0, 0}})};
  scene.sync = {Meet{{"A", "B"}, {0, 0}, 1.2}};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const CharacterSchedule &a = (*s)[0], &b = (*s)[1];
  EXPECT_NEAR(glm::length(a.points.back() - b.points.back()), 1.2, 1e-9);
  EXPECT_NEAR(glm::length(0.5 * (a.points.back() + b.points.back())), 0.0, 1e-9) << "around at";
  ASSERT_TRUE(a.end_face && b.end_face);
  const glm::dvec2 ab = b.points.back() - a.points.back();
  EXPECT_NEAR(WrapAngle(*a.end_face - std::atan2(ab.x, ab.y)), 0.0, 1e-9) << "A faces B";
  EXPECT_NEAR(WrapAngle(*b.end_face - std::atan2(-ab.x, -ab.y)), 0.0, 1e-9) << "B faces A";
  EXPECT_TRUE(a.stretches.back().stops && b.stretches.back().stops);
  EXPECT_LE(std::abs(a.stretches.back().arrive - b.stretches.back().arrive), 1.0 / scene.fps);
}

TEST(SynchronizeTest, AtACrossingTheLowerPriorityYieldsAndTheHigherKeepsItsTiming) {
  for (const bool a_first : {true, false}) {
    Scene scene;
    scene.characters = {Walker("A", {-5, 0}, {{5, 0}}, a_first ? 1 : 0),
                        Walker("B", {0, -5}, {{0, 5}}, a_first ? 0 : 1)};
    const auto ranges = Ranges(scene);
    auto before = ScheduleScene(scene, ranges);
    ASSERT_TRUE(before.ok());
    ASSERT_LT(Closest((*before)[0], (*before)[1], 30, 12), 0.1) << "they would collide";
    auto s = Plan(scene);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    const int high = a_first ? 0 : 1, low = 1 - high;
    EXPECT_GE(Closest((*s)[0], (*s)[1], 30, 20), 0.5);
    EXPECT_NEAR((*s)[high].stretches[0].arrive, (*before)[high].stretches[0].arrive, 0.1);
    EXPECT_TRUE((*s)[high].adjustments.empty());
    ASSERT_FALSE((*s)[low].adjustments.empty());
    EXPECT_NE((*s)[low].adjustments[0].find("yields to " + scene.characters[high].name),
              std::string::npos)
        << (*s)[low].adjustments[0];
    EXPECT_GT((*s)[low].stretches[0].arrive, (*before)[low].stretches[0].arrive);
  }
}

TEST(SynchronizeTest, HeadOnTheLowerPriorityStepsAsideByAtMostHalfAMetre) {
  // On one line in opposite directions, no delay helps: B steps aside.
  Scene scene;
  scene.characters = {Walker("A", {-5, 0}, {{5, 0}}, 1), Walker("B", {5, 0.1}, {{-5, 0.1}}, 0)};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_GE(Closest((*s)[0], (*s)[1], 30, 20), 0.5);
  EXPECT_DOUBLE_EQ((*s)[0].stretches[0].arrive, 10.0 / 1.2) << "A keeps its timing";
  double aside = 0.0;
  for (const glm::dvec2& p : (*s)[1].route) aside = std::max(aside, std::abs(p.y - 0.1));
  EXPECT_GT(aside, 0.1);
  EXPECT_LE(aside, 0.5 + 1e-9);
  ASSERT_FALSE((*s)[1].adjustments.empty());
  EXPECT_NE((*s)[1].adjustments.back().find("steps"), std::string::npos);
  EXPECT_NEAR((*s)[1].route_distance.back(), (*s)[1].stretches[0].length, 1e-9)
      << "the length follows the longer route";
}

TEST(SynchronizeTest, ALowerPriorityStandingInTheWayStepsOutOfIt) {
  // B has arrived and stands on A's line when A passes: no delay helps, stepping sideways
  // along A's line does not either; it steps forward.
  Scene scene;
  scene.characters = {Walker("A", {-5, 0}, {{5, 0}}, 1), Walker("B", {0, -3}, {{0, 0.1}}, 0)};
  auto s = Plan(scene);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_GE(Closest((*s)[0], (*s)[1], 30, 20), 0.5);
  EXPECT_DOUBLE_EQ((*s)[0].stretches[0].arrive, 10.0 / 1.2) << "A keeps its timing";
  const glm::dvec2 end = ScheduledPosition((*s)[1], 20.0);
  EXPECT_GT(glm::length(end - glm::dvec2(0, 0.1)), 0.3);
  EXPECT_LE(glm::length(end - glm::dvec2(0, 0.1)), 0.5 + 1e-9) << "at most 0.5 m aside";
  ASSERT_FALSE((*s)[1].adjustments.empty());
  EXPECT_NE((*s)[1].adjustments.back().find("forward"), std::string::npos)
      << (*s)[1].adjustments.back();
}

TEST(SynchronizeTest, CharactersThatStartTooCloseAreRefused) {
  Scene scene;
  scene.characters = {Walker("A", {0, 0}, {{0, 5}}), Walker("B", {0.3, 0}, {{3, -5}})};
  auto s = Plan(scene);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(), "sync: A and B start 0.30 m apart (at least 0.5 m)");
}

TEST(SynchronizeTest, TheSameSceneGivesTheSameSchedules) {
  Scene scene;
  for (int k = 0; k < 6; ++k) {
    const double angle = k * kPi / 6.0;
    const glm::dvec2 d(std::cos(angle), std::sin(angle));
    scene.characters.push_back(
        Walker(std::string(1, static_cast<char>('A' + k)), -5.0 * d, {5.0 * d}, k % 3));
  }
  auto one = Plan(scene), two = Plan(scene);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  ASSERT_TRUE(two.ok());
  for (size_t c = 0; c < scene.characters.size(); ++c) {
    EXPECT_EQ((*one)[c].adjustments, (*two)[c].adjustments);
    EXPECT_EQ((*one)[c].stretches[0].arrive, (*two)[c].stretches[0].arrive);
    ASSERT_EQ((*one)[c].route.size(), (*two)[c].route.size());
    for (size_t i = 0; i < (*one)[c].route.size(); ++i)
      EXPECT_EQ((*one)[c].route[i], (*two)[c].route[i]);
    for (size_t d = c + 1; d < scene.characters.size(); ++d) {
      EXPECT_GE(Closest((*one)[c], (*one)[d], 30, 40), 0.5) << c << " and " << d;
    }
  }
}

TEST(SynchronizeTest, BadConstraintsNameThemselves) {
  Scene scene;
  scene.characters = {Walker("A", {0, 0}, {{0, 8}}), Walker("B", {3, 0}, {{3, 9}})};
  scene.sync = {ArriveTogether{{{"A", 0}, {"C", 0}}}};
  auto unknown = Plan(scene);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.status().message().find("sync[0].arrive_together: no character 'C'"),
            std::string::npos)
      << unknown.status().message();

  // A's arrival is asked, and earlier than B can be there.
  scene.sync = {ArriveTogether{{{"A", 0}, {"B", 0}}}};
  scene.characters[0].path[0].arrive_at = 6.0;
  auto asked = Plan(scene);
  ASSERT_FALSE(asked.ok());
  EXPECT_NE(asked.status().message().find("A's waypoint 0 is asked at 6.00 s"), std::string::npos)
      << asked.status().message();

  scene.characters[0].path[0].arrive_at.reset();
  scene.sync = {StartAfter{"B", {"A", 3}}};
  auto waypoint = Plan(scene);
  ASSERT_FALSE(waypoint.ok());
  EXPECT_NE(waypoint.status().message().find("A has no waypoint 3"), std::string::npos);
}

// A crowd of `count` walkers with `points` random waypoints each in a `side` m square, starts
// at least 1 m apart; priorities 0..2 except the first, the one highest. A 64-bit LCG, not
// <random>'s distributions, so that every standard library draws the same scene.
Scene RandomCrowd(uint64_t seed, int count, int points, double side) {
  uint64_t state = seed;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / static_cast<double>(1ull << 53);
  };
  Scene scene;
  std::vector<glm::dvec2> starts;
  while (static_cast<int>(starts.size()) < count) {
    const glm::dvec2 p(next() * side, next() * side);
    bool apart = true;
    for (const glm::dvec2& q : starts) apart = apart && glm::length(p - q) >= 1.0;
    if (apart) starts.push_back(p);
  }
  for (int c = 0; c < count; ++c) {
    std::vector<glm::dvec2> to;
    for (int k = 0; k < points; ++k) to.emplace_back(next() * side, next() * side);
    const int priority = c == 0 ? 10 : static_cast<int>(next() * 3.0);
    scene.characters.push_back(Walker("C" + std::to_string(c), starts[c], to, priority));
  }
  return scene;
}

TEST(SynchronizeTest, ARandomCrowdOfTwentySolvesWithEveryPairHalfAMetreApart) {
  // 20 characters x 4 points in a 30 m square: the greedy pair-by-pair controller solved 3 of
  // 5 such scenes; the priority-ordered reservation must solve each of these seeds.
  for (const uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const Scene scene = RandomCrowd(seed, 20, 4, 30.0);
    const auto ranges = Ranges(scene);
    auto before = ScheduleScene(scene, ranges);
    ASSERT_TRUE(before.ok()) << before.status().ToString();
    auto s = Plan(scene);
    ASSERT_TRUE(s.ok()) << "seed " << seed << ": " << s.status().ToString();
    double end = 0.0;
    for (const CharacterSchedule& c : *s) end = std::max(end, c.stretches.back().leave + 1.0);
    for (size_t a = 0; a < s->size(); ++a) {
      for (size_t b = a + 1; b < s->size(); ++b) {
        EXPECT_GE(Closest((*s)[a], (*s)[b], scene.fps, end), 0.5)
            << "seed " << seed << ": " << a << " and " << b;
      }
    }
    // The highest priority is scheduled first against nothing: unchanged.
    const CharacterSchedule& top = (*s)[0];
    EXPECT_TRUE(top.adjustments.empty()) << "seed " << seed << ": " << top.adjustments[0];
    ASSERT_EQ(top.stretches.size(), (*before)[0].stretches.size());
    for (size_t k = 0; k < top.stretches.size(); ++k) {
      EXPECT_EQ(top.stretches[k].arrive, (*before)[0].stretches[k].arrive);
      EXPECT_EQ(top.stretches[k].leave, (*before)[0].stretches[k].leave);
    }
    EXPECT_EQ(top.route, (*before)[0].route);
    // Someone had to yield, or the scene tested nothing.
    size_t yielded = 0;
    for (const CharacterSchedule& c : *s) yielded += c.adjustments.empty() ? 0 : 1;
    EXPECT_GT(yielded, 0u) << "seed " << seed;
  }
}

}  // namespace
}  // namespace motionkb
