// The motionkb extras of glTF files (importers/gltf_extras.h, docs/gltf.md "Extras"): what the
// writers put in reads back, and extras of the wrong shape (another tool's, or edited by hand)
// read as absent instead of failing or reading as something else.
#include "importers/gltf_extras.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "base/content_hash.h"

namespace motionkb::gltf_extras {
namespace {

using Value = tinygltf::Value;

Value Obj(Value::Object object) { return Value(std::move(object)); }
// Not Value("text"): a const char* converts to bool before std::string.
Value Str(const char* text) { return Value(std::string(text)); }
Value Ours(Value::Object object) { return Obj({{kKey, Obj(std::move(object))}}); }

Skeleton LimitedPair() {
  Skeleton s;
  s.name = "pair";
  s.unit_scale = 0.01f;
  s.joints = {{"hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt},
              {"knee",
               0,
               {0.0f, -0.4f, 0.0f},
               JointLimits{EulerOrder::kXYZ, {-2.5f, -0.125f, 0.0f}, {0.25f, 0.125f, 1.0f}}}};
  return s;
}

TEST(GltfExtrasTest, AssetExtrasNameTheFormatVersion) {
  const Value asset = AssetExtras();
  ASSERT_TRUE(asset.Has(kKey));
  ASSERT_TRUE(asset.Get(kKey).Has("format_version"));
  EXPECT_EQ(asset.Get(kKey).Get("format_version").GetNumberAsInt(), kFormatVersion);
}

TEST(GltfExtrasTest, SkeletonFactsAndJointLimitsReadBack) {
  const Skeleton s = LimitedPair();
  const Value root = JointExtras(s, 0);
  const SkeletonFacts facts = ReadSkeletonExtras(root);
  EXPECT_EQ(facts.name, "pair");
  ASSERT_TRUE(facts.unit_scale.has_value());
  EXPECT_EQ(*facts.unit_scale, 0.01f);
  EXPECT_FALSE(ReadJointLimits(root).has_value()) << "the root has no limits";

  const Value knee = JointExtras(s, 1);
  EXPECT_FALSE(ReadSkeletonExtras(knee).name.has_value()) << "skeleton facts are on the root";
  const std::optional<JointLimits> limits = ReadJointLimits(knee);
  ASSERT_TRUE(limits.has_value());
  EXPECT_EQ(limits->order, EulerOrder::kXYZ);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(limits->min[a], s.joints[1].limits->min[a], 1e-6f) << a;
    EXPECT_NEAR(limits->max[a], s.joints[1].limits->max[a], 1e-6f) << a;
  }
  // In degrees on disk.
  EXPECT_NEAR(knee.Get(kKey).Get("limits").Get("min_deg").Get(0).GetNumberAsDouble(),
              -2.5 * 180.0 / 3.14159265358979323846, 1e-4);

  Skeleton bare = s;
  bare.joints[1].limits.reset();
  EXPECT_FALSE(JointExtras(bare, 1).IsObject()) << "nothing to say: null";
}

TEST(GltfExtrasTest, MalformedSkeletonAndLimitExtrasReadAsAbsent) {
  EXPECT_FALSE(ReadSkeletonExtras(Value()).name.has_value());
  EXPECT_FALSE(ReadSkeletonExtras(Ours({{"skeleton", Str("pair")}})).name.has_value());
  const SkeletonFacts bad_scale = ReadSkeletonExtras(
      Ours({{"skeleton", Obj({{"name", Value(3.0)}, {"unit_scale", Value(-1.0)}})}}));
  EXPECT_FALSE(bad_scale.name.has_value()) << "a name that is not a string";
  EXPECT_FALSE(bad_scale.unit_scale.has_value()) << "a scale that is not positive";
  EXPECT_FALSE(ReadSkeletonExtras(Ours({{"skeleton", Obj({{"unit_scale", Value(0.0)}})}}))
                   .unit_scale.has_value());

  const Value three(Value::Array{Value(1.0), Value(2.0), Value(3.0)});
  const Value two(Value::Array{Value(1.0), Value(2.0)});
  auto limits = [&](Value order, Value min, Value max) {
    return ReadJointLimits(
        Ours({{"limits", Obj({{"order", std::move(order)}, {"min_deg", min}, {"max_deg", max}})}}));
  };
  EXPECT_TRUE(limits(Str("ZXY"), three, three).has_value()) << "the well-formed control";
  EXPECT_FALSE(limits(Str("QXY"), three, three).has_value()) << "an unknown order";
  EXPECT_FALSE(limits(Value(1.0), three, three).has_value()) << "an order that is not a string";
  EXPECT_FALSE(limits(Str("ZXY"), two, three).has_value()) << "two angles";
  EXPECT_FALSE(limits(Str("ZXY"), three, Str("wide")).has_value());
  EXPECT_FALSE(ReadJointLimits(Ours({{"limits", Str("none")}})).has_value());
  EXPECT_FALSE(ReadJointLimits(Obj({{"other_tool", Obj({})}})).has_value());
}

TEST(GltfExtrasTest, EndSiteIndicesReadBackAndRejectNonIndices) {
  EXPECT_EQ(ReadEndSiteIndex(EndSiteExtras(0)), 0);
  EXPECT_EQ(ReadEndSiteIndex(EndSiteExtras(7)), 7);
  EXPECT_FALSE(ReadEndSiteIndex(Value()).has_value());
  EXPECT_FALSE(ReadEndSiteIndex(Ours({{"end_site", Value(-1)}})).has_value());
  EXPECT_FALSE(ReadEndSiteIndex(Ours({{"end_site", Value(1.5)}})).has_value());
  EXPECT_FALSE(ReadEndSiteIndex(Ours({{"end_site", Value(2e9)}})).has_value());
  EXPECT_FALSE(ReadEndSiteIndex(Ours({{"end_site", Str("3")}})).has_value());
}

Clip TaggedClip() {
  Clip clip;
  clip.name = "walk";
  clip.group = "loco/walk";
  clip.tags = {{"actor", "kim"}, {"take", "3"}};
  clip.description = "a walk";
  clip.source_file = "walk.bvh";
  clip.content_hash = "xxh3-128:00112233445566778899aabbccddeeff";
  clip.fps = 30.0;
  clip.joint_count = 1;
  for (int f = 0; f < 4; ++f) {
    clip.root_positions.push_back({0.0f, 1.0f, 0.1f * f});
    clip.rotations.push_back(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  }
  return clip;
}

TEST(GltfExtrasTest, AnimationExtrasReadBack) {
  const Clip clip = TaggedClip();
  const Value extras = AnimationExtras(clip, "xxh3-128:ffeeddccbbaa99887766554433221100");
  const ClipFacts facts = ReadAnimationExtras(extras);
  EXPECT_EQ(facts.fps, 30.0);
  EXPECT_EQ(facts.name, "walk");
  EXPECT_EQ(facts.group, "loco/walk");
  EXPECT_EQ(facts.description, "a walk");
  EXPECT_EQ(facts.source_file, "walk.bvh");
  EXPECT_EQ(facts.content_hash, clip.content_hash);
  EXPECT_EQ(facts.motion_hash, "xxh3-128:ffeeddccbbaa99887766554433221100");
  EXPECT_EQ(facts.frame_count, 4);
  ASSERT_TRUE(facts.tags.has_value());
  EXPECT_EQ(*facts.tags, clip.tags);
  EXPECT_FALSE(ReadAnimationAnalysis(extras).has_value()) << "no analysis was written";
}

TEST(GltfExtrasTest, MalformedAnimationExtrasReadAsAbsentFieldByField) {
  const ClipFacts none = ReadAnimationExtras(Value());
  EXPECT_FALSE(none.fps || none.name || none.tags || none.frame_count);

  const Value bad = Obj({{"fps", Value(-30.0)},
                         {kKey, Obj({{"name", Value(1.0)},
                                     {"group", Str("ok")},
                                     {"frame_count", Value(-2.0)},
                                     {"tags", Obj({{"a", Str("x")}, {"b", Value(2.0)}})}})}});
  const ClipFacts facts = ReadAnimationExtras(bad);
  EXPECT_FALSE(facts.fps.has_value()) << "fps must be positive";
  EXPECT_FALSE(facts.name.has_value()) << "a name that is not a string";
  EXPECT_EQ(facts.group, "ok") << "one bad field does not spoil the others";
  EXPECT_FALSE(facts.frame_count.has_value()) << "a negative frame count";
  EXPECT_FALSE(facts.tags.has_value()) << "a tag that is not a string drops the tags whole";

  const ClipFacts fps_only = ReadAnimationExtras(Obj({{"fps", Value(24.0)}, {kKey, Str("x")}}));
  EXPECT_EQ(fps_only.fps, 24.0) << "fps sits beside our object, not in it";
  EXPECT_FALSE(fps_only.name.has_value());
}

TEST(GltfExtrasTest, AnalysisReadsBackInRadiansWithUnmeasuredFactsLeftOut) {
  const Clip clip = TaggedClip();
  ClipAnalysis a;
  a.frame_count = clip.frame_count();
  a.fps = clip.fps;
  a.feet = FeetSource::kNames;
  a.gait = GaitClass::kWalk;
  a.note = "checked";
  a.facts.speed = 1.25f;
  a.facts.turn_rate = 0.5f;        // rad/s, written as degrees
  a.facts.travel_heading = -1.0f;  // rad
  a.facts.cadence = kNoFact;       // left out
  a.leg_length = 0.9f;
  a.max_flight_seconds = 0.0f;
  a.step_count = 2;
  a.contacts = {{Side::kLeft, 0, 2, true}};
  GaitCycle cycle;
  cycle.foot = Side::kRight;
  cycle.first = 1;
  cycle.last = 3;
  cycle.gait = GaitClass::kRun;
  cycle.facts.speed = 2.0f;
  a.cycles = {cycle};
  const Value extras = AnimationExtras(clip, "", &a);
  const Value& written = extras.Get(kKey).Get("analysis");
  EXPECT_FALSE(written.Get("facts").Has("cadence")) << "unmeasured facts are left out";
  EXPECT_NEAR(written.Get("facts").Get("turn_rate_deg").GetNumberAsDouble(),
              0.5 * 180.0 / 3.14159265358979323846, 1e-4);

  const std::optional<ClipAnalysis> read = ReadAnimationAnalysis(extras);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->version, a.version);
  EXPECT_EQ(read->frame_count, 4);
  EXPECT_EQ(read->fps, 30.0);
  EXPECT_EQ(read->feet, FeetSource::kNames);
  EXPECT_EQ(read->gait, GaitClass::kWalk);
  EXPECT_EQ(read->note, "checked");
  EXPECT_EQ(read->facts.speed, 1.25f);
  EXPECT_NEAR(read->facts.turn_rate, 0.5f, 1e-6f);
  EXPECT_NEAR(read->facts.travel_heading, -1.0f, 1e-6f);
  EXPECT_TRUE(std::isnan(read->facts.cadence));
  EXPECT_TRUE(std::isnan(read->speed_min)) << "never measured, never written";
  EXPECT_EQ(read->leg_length, 0.9f);
  EXPECT_EQ(read->step_count, 2);
  ASSERT_EQ(read->contacts.size(), 1u);
  EXPECT_EQ(read->contacts[0].foot, Side::kLeft);
  EXPECT_EQ(read->contacts[0].last, 2);
  EXPECT_TRUE(read->contacts[0].step);
  ASSERT_EQ(read->cycles.size(), 1u);
  EXPECT_EQ(read->cycles[0].foot, Side::kRight);
  EXPECT_EQ(read->cycles[0].gait, GaitClass::kRun);
  EXPECT_EQ(read->cycles[0].facts.speed, 2.0f);
}

TEST(GltfExtrasTest, MalformedAnalysisEntriesAreLeftOut) {
  EXPECT_FALSE(ReadAnimationAnalysis(Ours({{"analysis", Obj({})}})).has_value())
      << "no version: not an analysis";
  EXPECT_FALSE(
      ReadAnimationAnalysis(Ours({{"analysis", Obj({{"version", Value(1.5)}})}})).has_value());
  const Value::Array contacts = {
      Obj({{"foot", Str("left")},
           {"step", Value(true)},
           {"first_frame", Value(0)},
           {"last_frame", Value(3)}}),  // kept
      Obj({{"foot", Str("middle")},
           {"step", Value(true)},
           {"first_frame", Value(0)},
           {"last_frame", Value(3)}}),  // no such foot
      Obj({{"foot", Str("left")},
           {"step", Value(1.0)},
           {"first_frame", Value(0)},
           {"last_frame", Value(3)}}),  // step not a boolean
      Obj({{"foot", Str("right")},
           {"step", Value(false)},
           {"first_frame", Value(5)},
           {"last_frame", Value(2)}}),  // frames out of order
  };
  const Value::Array cycles = {
      Obj({{"foot", Str("right")}, {"first_frame", Value(-1)}, {"last_frame", Value(2)}}),
      Obj({{"foot", Str("right")},
           {"first_frame", Value(1)},
           {"last_frame", Value(4)},
           {"gait", Str("gallop")},
           {"facts", Str("fast")}}),  // kept, gait and facts unknown
  };
  const Value extras = Ours({{"analysis", Obj({{"version", Value(1)},
                                               {"feet", Str("psychic")},
                                               {"step_count", Value(-4)},
                                               {"max_flight_seconds", Str("long")},
                                               {"contacts", Value(contacts)},
                                               {"cycles", Value(cycles)}})}});
  const std::optional<ClipAnalysis> read = ReadAnimationAnalysis(extras);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->feet, FeetSource::kNone);
  EXPECT_EQ(read->step_count, 0);
  EXPECT_EQ(read->max_flight_seconds, 0.0f);
  ASSERT_EQ(read->contacts.size(), 1u);
  EXPECT_EQ(read->contacts[0].last, 3);
  ASSERT_EQ(read->cycles.size(), 1u);
  EXPECT_EQ(read->cycles[0].first, 1);
  EXPECT_EQ(read->cycles[0].gait, GaitClass::kUnknown);
  EXPECT_TRUE(std::isnan(read->cycles[0].facts.speed));
}

TEST(GltfExtrasTest, MotionHashIsXxh3OfTheFloatBytesInOrderHoweverTheyAreFed) {
  const std::vector<float> values = {0.0f, 1.5f, -2.25f, 1e-7f, 3.0f};
  std::string bytes(values.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());

  MotionHasher whole;
  whole.Add(values);
  const std::string hash = whole.Finish();
  EXPECT_EQ(hash, ContentHash(bytes)) << "the same hash and spelling as ContentHash";
  EXPECT_EQ(hash.rfind("xxh3-128:", 0), 0u);
  EXPECT_EQ(hash.size(), 9u + 32u);

  MotionHasher pieces;
  pieces.Add(std::span<const float>(values).first(2));
  pieces.Add(std::span<const float>(values).subspan(2));
  EXPECT_EQ(pieces.Finish(), hash) << "streaming: the split does not matter";

  MotionHasher reordered;
  reordered.Add(std::span<const float>(values).subspan(2));
  reordered.Add(std::span<const float>(values).first(2));
  EXPECT_NE(reordered.Finish(), hash) << "the order does";

  MotionHasher empty;
  EXPECT_EQ(empty.Finish(), ContentHash(""));
}

}  // namespace
}  // namespace motionkb::gltf_extras
