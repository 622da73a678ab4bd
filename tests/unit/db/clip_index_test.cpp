// The clip index (db/clip_index.h): the order of its entries, the group ranges, the tag posting
// lists with the derived gait tag, the spreads ranking divides by, and Load from a library's
// analysis tables (facts read back bit for bit, NULL facts as kNoFact).
#include "db/clip_index.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "db/library.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

MotionFacts Facts(float speed, float heading = 0.0f) {
  MotionFacts f;
  f.speed = speed;
  f.stride = 1.0f;
  f.cadence = 100.0f;
  f.turn_rate = 0.0f;
  f.travel_heading = heading;
  f.travel_direction = 0.0f;
  f.vertical_range = 0.05f;
  return f;
}

ClipIndex::ClipRecord Record(int64_t id, const std::string& name, const std::string& group,
                             float speed) {
  ClipIndex::ClipRecord r;
  r.id = id;
  r.name = name;
  r.group = group;
  r.frame_count = 31;
  r.duration = 1.0;
  r.gait = GaitClass::kWalk;
  r.analysed = true;
  r.facts = Facts(speed);
  return r;
}

ClipIndex::SegmentRecord Segment(int64_t clip_id, int index, int first, int last, float speed) {
  return {clip_id, index, first, last, (last - first) / 30.0, GaitClass::kWalk, Facts(speed)};
}

TEST(ClipIndexTest, FactNamesAndAnglesAreAsDocumented) {
  EXPECT_STREQ(FactName(Fact::kSpeed), "speed");
  EXPECT_STREQ(FactName(Fact::kTurnRate), "turn_rate");
  EXPECT_STREQ(FactName(Fact::kTravelDirection), "travel_direction");
  EXPECT_STREQ(FactName(Fact::kDuration), "duration");
  EXPECT_TRUE(FactIsAngle(Fact::kTravelHeading));
  EXPECT_TRUE(FactIsAngle(Fact::kTravelDirection));
  EXPECT_FALSE(FactIsAngle(Fact::kTurnRate)) << "a rate, not a direction on the circle";
  EXPECT_FALSE(FactIsAngle(Fact::kSpeed));
}

TEST(ClipIndexTest, EntriesAreClipsThenSegmentsByGroupThenSpeedWithMissingSpeedsLast) {
  std::vector<ClipIndex::ClipRecord> clips = {
      Record(3, "c", "walk", 1.5f), Record(1, "a", "walk", 1.0f), Record(2, "b", "run", 3.0f),
      Record(4, "d", "walk", kNoFact)};
  const std::vector<ClipIndex::SegmentRecord> segments = {
      Segment(1, 0, 0, 10, 1.2f), Segment(1, 1, 10, 20, 0.8f), Segment(2, 0, 0, 8, 3.1f),
      Segment(99, 0, 0, 10, 1.0f)};  // of no clip: dropped
  const ClipIndex index = ClipIndex::Build(clips, segments);

  ASSERT_EQ(index.clip_count(), 4);
  EXPECT_EQ(index.clip_name(0), "a") << "clips are ordered by name";
  EXPECT_EQ(index.clip_id(0), 1);
  EXPECT_EQ(index.ClipOrdinal(3), 2);
  EXPECT_EQ(index.ClipOrdinal(99), -1);
  ASSERT_EQ(index.group_count(), 2);
  EXPECT_EQ(index.group_path(0), "run");
  EXPECT_EQ(index.group_path(1), "walk");

  ASSERT_EQ(index.entry_count(), 7u) << "4 clips and 3 segments of known clips";
  const auto [run_begin, run_end] = index.GroupRange(EntryKind::kClip, 0);
  EXPECT_EQ(run_end - run_begin, 1u);
  const auto [walk_begin, walk_end] = index.GroupRange(EntryKind::kClip, 1);
  ASSERT_EQ(walk_end - walk_begin, 3u);
  EXPECT_EQ(index.fact(Fact::kSpeed, walk_begin), 1.0f);
  EXPECT_EQ(index.fact(Fact::kSpeed, walk_begin + 1), 1.5f);
  EXPECT_TRUE(std::isnan(index.fact(Fact::kSpeed, walk_begin + 2))) << "missing speeds last";
  EXPECT_EQ(index.clip_name(index.entry_clip(walk_begin + 2)), "d");

  const auto [seg_begin, seg_end] = index.GroupRange(EntryKind::kSegment, 1);
  ASSERT_EQ(seg_end - seg_begin, 2u);
  EXPECT_EQ(index.kind(seg_begin), EntryKind::kSegment);
  EXPECT_EQ(index.fact(Fact::kSpeed, seg_begin), 0.8f);
  EXPECT_EQ(index.segment_index(seg_begin), 1);
  EXPECT_EQ(index.first_frame(seg_begin), 10);
  EXPECT_EQ(index.last_frame(seg_begin), 20);
  EXPECT_DOUBLE_EQ(index.fact(Fact::kDuration, seg_begin), static_cast<float>(10 / 30.0));
  for (size_t i = 0; i < index.entry_count(); ++i) {
    if (index.kind(i) == EntryKind::kClip) {
      EXPECT_LT(i, seg_begin) << "every clip entry comes before every segment";
      EXPECT_EQ(index.segment_index(i), -1);
      EXPECT_EQ(index.first_frame(i), 0);
      EXPECT_EQ(index.last_frame(i), 30);
    }
  }
  const auto [run_seg_begin, run_seg_end] = index.GroupRange(EntryKind::kSegment, 0);
  EXPECT_EQ(run_seg_end - run_seg_begin, 1u) << "run has b's one segment";
}

TEST(ClipIndexTest, TagsAreFoundByKeyAndByKeyValueAndAnalysisAddsTheGaitTag) {
  ClipIndex::ClipRecord own = Record(1, "own", "g", 1.0f);
  own.tags = {{"gait", "limp"}, {"actor", "kim"}};
  ClipIndex::ClipRecord derived = Record(2, "derived", "g", 1.2f);
  derived.gait = GaitClass::kRun;
  derived.tags = {{"actor", "lee"}};
  ClipIndex::ClipRecord unanalysed = Record(3, "unanalysed", "g", kNoFact);
  unanalysed.analysed = false;
  const ClipIndex index = ClipIndex::Build({own, derived, unanalysed}, {});

  const int actor = index.FindTag("actor", std::nullopt);
  ASSERT_GE(actor, 0);
  const std::span<const int32_t> actors = index.TagClips(actor);
  ASSERT_EQ(actors.size(), 2u);
  EXPECT_LT(actors[0], actors[1]) << "posting lists ascend";
  const int kim = index.FindTag("actor", std::string("kim"));
  ASSERT_GE(kim, 0);
  ASSERT_EQ(index.TagClips(kim).size(), 1u);
  EXPECT_EQ(index.clip_name(index.TagClips(kim)[0]), "own");

  EXPECT_EQ(index.FindTag("gait", std::string("walk")), -1)
      << "the derived tag never overrides the clip's own gait tag";
  const int limp = index.FindTag("gait", std::string("limp"));
  ASSERT_GE(limp, 0);
  EXPECT_EQ(index.clip_name(index.TagClips(limp)[0]), "own");
  const int run = index.FindTag("gait", std::string("run"));
  ASSERT_GE(run, 0);
  EXPECT_EQ(index.clip_name(index.TagClips(run)[0]), "derived");
  EXPECT_EQ(index.TagClips(index.FindTag("gait", std::nullopt)).size(), 2u)
      << "a clip without a stored analysis gets no gait tag";

  EXPECT_EQ(index.FindTag("nope", std::nullopt), -1);
  EXPECT_EQ(index.FindTag("actor", std::string("nobody")), -1);
}

TEST(ClipIndexTest, SpreadsAreStandardDeviationsWithFloorsAndCircularForAngles) {
  // One entry: nothing varies, so every spread is its floor.
  const ClipIndex one = ClipIndex::Build({Record(1, "a", "g", 1.0f)}, {});
  EXPECT_FLOAT_EQ(one.spread(Fact::kSpeed), 0.05f);
  EXPECT_FLOAT_EQ(one.spread(Fact::kCadence), 2.0f);
  EXPECT_FLOAT_EQ(one.spread(Fact::kTravelHeading),
                  static_cast<float>(5.0 * std::numbers::pi / 180.0));

  // Speeds 1 and 3: a population standard deviation of 1.
  const ClipIndex two =
      ClipIndex::Build({Record(1, "a", "g", 1.0f), Record(2, "b", "g", 3.0f)}, {});
  EXPECT_NEAR(two.spread(Fact::kSpeed), 1.0f, 1e-6f);

  // Headings just either side of +-pi are 0.2 rad apart on the circle, not 2 pi - 0.2.
  const float pi = static_cast<float>(std::numbers::pi);
  ClipIndex::ClipRecord a = Record(1, "a", "g", 1.0f);
  ClipIndex::ClipRecord b = Record(2, "b", "g", 1.0f);
  a.facts.travel_heading = pi - 0.1f;
  b.facts.travel_heading = -pi + 0.1f;
  const ClipIndex wrap = ClipIndex::Build({a, b}, {});
  EXPECT_NEAR(wrap.spread(Fact::kTravelHeading), 0.1f, 0.005f);

  // Unmeasured facts do not count: one finite speed among NaNs is the floor again.
  const ClipIndex sparse = ClipIndex::Build(
      {Record(1, "a", "g", 1.0f), Record(2, "b", "g", kNoFact), Record(3, "c", "g", kNoFact)}, {});
  EXPECT_FLOAT_EQ(sparse.spread(Fact::kSpeed), 0.05f);
}

TEST(ClipIndexTest, AnEmptyIndexHasNoEntriesAndFloorSpreads) {
  const ClipIndex index = ClipIndex::Build({}, {Segment(1, 0, 0, 10, 1.0f)});
  EXPECT_EQ(index.clip_count(), 0);
  EXPECT_EQ(index.group_count(), 0);
  EXPECT_EQ(index.entry_count(), 0u);
  EXPECT_EQ(index.FindTag("gait", std::nullopt), -1);
  EXPECT_FLOAT_EQ(index.spread(Fact::kDuration), 0.1f);
}

// ---------------------------------------------------------------- Load

Skeleton TwoJoints() {
  Skeleton s;
  s.name = "pair";
  s.joints = {{"hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt},
              {"spine", 0, {0.0f, 0.2f, 0.0f}, std::nullopt}};
  return s;
}

Clip StillClip(const std::string& name, const std::string& group, int64_t skeleton_id, int frames,
               double fps) {
  Clip clip;
  clip.name = name;
  clip.group = group;
  clip.skeleton_id = skeleton_id;
  clip.joint_count = 2;
  clip.fps = fps;
  for (int f = 0; f < frames; ++f) {
    clip.root_positions.push_back({0.0f, 0.9f, 0.0f});
    clip.rotations.insert(clip.rotations.end(), 2, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  }
  return clip;
}

TEST(ClipIndexLoadTest, LoadReadsClipsTagsAndSegmentsFromTheAnalysisTables) {
  testing::TempDir dir;
  auto opened = Library::Open(dir.File("library.mkb"));
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Library& library = **opened;
  auto skeleton = library.PutSkeleton(TwoJoints());
  ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
  Clip walk = StillClip("walk", "loco/walk", *skeleton, 61, 30.0);
  walk.tags = {{"actor", "kim"}};
  auto walk_id = library.PutClip(walk);
  ASSERT_TRUE(walk_id.ok()) << walk_id.status().ToString();
  auto idle_id = library.PutClip(StillClip("idle", "idle", *skeleton, 11, 10.0));
  ASSERT_TRUE(idle_id.ok()) << idle_id.status().ToString();

  // An analysis with awkward floats and an unmeasured fact, and two cycles.
  ClipAnalysis a;
  a.frame_count = 61;
  a.fps = 30.0;
  a.feet = FeetSource::kNames;
  a.gait = GaitClass::kWalk;
  a.facts = Facts(1.2345678f, -2.5f);
  a.facts.cadence = kNoFact;
  a.facts.turn_rate = 0.1f;
  GaitCycle first;
  first.foot = Side::kLeft;
  first.first = 3;
  first.last = 33;
  first.gait = GaitClass::kWalk;
  first.facts = Facts(1.1f);
  GaitCycle second = first;
  second.foot = Side::kRight;
  second.first = 18;
  second.last = 49;
  second.gait = GaitClass::kRun;
  second.facts = Facts(1.3f);
  second.facts.stride = kNoFact;
  a.cycles = {first, second};
  ASSERT_TRUE(library.PutClipAnalysis(*walk_id, a).ok());

  auto loaded = ClipIndex::Load(library);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const ClipIndex& index = *loaded;
  ASSERT_EQ(index.clip_count(), 2);
  const int w = index.ClipOrdinal(*walk_id);
  ASSERT_GE(w, 0);
  EXPECT_EQ(index.clip_name(w), "walk");
  EXPECT_EQ(index.group_path(index.clip_group(w)), "loco/walk");

  size_t clip_entry = index.entry_count();
  std::vector<size_t> segment_entries;
  for (size_t i = 0; i < index.entry_count(); ++i) {
    if (index.entry_clip(i) != w) continue;
    if (index.kind(i) == EntryKind::kClip) clip_entry = i;
    if (index.kind(i) == EntryKind::kSegment) segment_entries.push_back(i);
  }
  ASSERT_LT(clip_entry, index.entry_count());
  EXPECT_EQ(index.fact(Fact::kSpeed, clip_entry), 1.2345678f) << "stored floats read back exactly";
  EXPECT_EQ(index.fact(Fact::kTravelHeading, clip_entry), -2.5f);
  EXPECT_EQ(index.fact(Fact::kTurnRate, clip_entry), 0.1f);
  EXPECT_TRUE(std::isnan(index.fact(Fact::kCadence, clip_entry))) << "NULL reads as kNoFact";
  EXPECT_FLOAT_EQ(index.fact(Fact::kDuration, clip_entry), 2.0f) << "(61 - 1) / 30 s";
  EXPECT_EQ(index.last_frame(clip_entry), 60);
  EXPECT_EQ(index.gait(clip_entry), GaitClass::kWalk);

  ASSERT_EQ(segment_entries.size(), 2u);
  // Ordered by speed: the 1.1 m/s cycle first.
  const size_t s0 = segment_entries[0], s1 = segment_entries[1];
  EXPECT_EQ(index.segment_index(s0), 0);
  EXPECT_EQ(index.first_frame(s0), 3);
  EXPECT_EQ(index.last_frame(s0), 33);
  EXPECT_FLOAT_EQ(index.fact(Fact::kDuration, s0), 1.0f) << "(33 - 3) / 30 s";
  EXPECT_EQ(index.fact(Fact::kSpeed, s1), 1.3f);
  EXPECT_TRUE(std::isnan(index.fact(Fact::kStride, s1)));
  EXPECT_EQ(index.gait(s1), GaitClass::kRun);

  const int kim = index.FindTag("actor", std::string("kim"));
  ASSERT_GE(kim, 0);
  ASSERT_EQ(index.TagClips(kim).size(), 1u);
  EXPECT_EQ(index.TagClips(kim)[0], w);
  EXPECT_GE(index.FindTag("gait", std::string("walk")), 0) << "the stored gait class as a tag";

  // Idle: 11 frames at 10 fps.
  const int i = index.ClipOrdinal(*idle_id);
  ASSERT_GE(i, 0);
  for (size_t e = 0; e < index.entry_count(); ++e) {
    if (index.entry_clip(e) == i && index.kind(e) == EntryKind::kClip) {
      EXPECT_FLOAT_EQ(index.fact(Fact::kDuration, e), 1.0f);
    }
  }
}

TEST(ClipIndexLoadTest, LoadInsideACallersTransactionUsesItsSnapshot) {
  testing::TempDir dir;
  auto opened = Library::Open(dir.File("library.mkb"));
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Library& library = **opened;
  auto skeleton = library.PutSkeleton(TwoJoints());
  ASSERT_TRUE(skeleton.ok());
  ASSERT_TRUE(library.PutClip(StillClip("one", "g", *skeleton, 5, 30.0)).ok());
  auto read = library.BeginReadTransaction();
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  auto loaded = ClipIndex::Load(library);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->clip_count(), 1);
  EXPECT_TRUE(read->Commit().ok()) << "Load left the caller's transaction open";
}

}  // namespace
}  // namespace motionkb
