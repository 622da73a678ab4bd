// The clip-making use cases of app/ (sample_clip, blend_poses, make_transition, retime_clip,
// measure_quality, synthesize_locomotion, fit_steps) over a small library of synthetic walks:
// what they make, and the bad requests each refuses naming the setting as the caller spells it.

#include <gtest/gtest.h>

#include <cmath>
#include <glm/glm.hpp>
#include <limits>
#include <string>

#include "app/blend_poses.h"
#include "app/fit_steps.h"
#include "app/make_transition.h"
#include "app/measure_quality.h"
#include "app/retime_clip.h"
#include "app/sample_clip.h"
#include "app/setting_spelling.h"
#include "app/synthesize_locomotion.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::GaitSpec;
using testing::MakeGait;
using testing::SyntheticGait;
using testing::SyntheticHumanoid;

TEST(SettingSpelling, FlagsAndFieldsNameASettingAsTheirUsersKnowIt) {
  EXPECT_EQ(FlagSpelling("half_life"), "--half-life");
  EXPECT_EQ(FlagSpelling("hold_seconds"), "--hold");
  EXPECT_EQ(FlagSpelling("distance"), "--distance");
  EXPECT_EQ(FlagSpelling("max_sources"), "--sources");
  EXPECT_EQ(FlagSpelling("types[1]"), "--type");  // the flag repeats; it is not numbered
  EXPECT_EQ(FieldSpelling("types[1]"), "field 'types[1]'");
  EXPECT_EQ(FieldSpelling("half_life"), "field 'half_life'");
}

TEST(ClipOperationRequests, BadSettingsAreNamedInTheCallersSpelling) {
  TransitionSettings transition;
  transition.half_life = 0.1;  // a crossfade has no half-life
  std::string bad;
  auto options = transition.Validate(FlagSpelling, &bad);
  ASSERT_FALSE(options.ok());
  EXPECT_EQ(options.status().message(), "--half-life applies to --method inertialize");
  EXPECT_EQ(bad, "half_life");
  transition.method = "teleport";
  options = transition.Validate(FieldSpelling, &bad);
  ASSERT_FALSE(options.ok());
  EXPECT_EQ(bad, "method");
  EXPECT_EQ(options.status().message().rfind("field 'method': ", 0), 0u)
      << options.status().message();

  FitStepsSettings steps;
  steps.distance = 3.0;
  steps.min_cadence = 100.0;  // applies with a time only
  Status s = steps.Validate(FieldSpelling, &bad);
  EXPECT_EQ(s.message(), "field 'min_cadence' applies with field 'time'");
  EXPECT_EQ(bad, "min_cadence");
  steps.min_cadence = 0.0;
  steps.hold_seconds = -1.0;
  s = steps.Validate(FlagSpelling, &bad);
  EXPECT_EQ(s.message(), "--hold must be a number of seconds >= 0");
  steps.hold_seconds = 0.25;
  EXPECT_TRUE(steps.Validate(FlagSpelling, &bad).ok());

  const RetimeRequest retime{.clip = "walk", .duration = 0.0};
  EXPECT_EQ(retime.Validate(FlagSpelling).message(),
            "--duration must be a positive number of seconds");

  SampleRequest sample{.clip = "walk", .time = std::numeric_limits<double>::quiet_NaN()};
  EXPECT_EQ(sample.Validate(FlagSpelling).status().message(),
            "--time must be a finite number of seconds");
  sample.time = 0.5;
  sample.euler_order = "XXY";
  EXPECT_EQ(sample.Validate(FieldSpelling).status().message(),
            "field 'euler_order' 'XXY' is not one of XYZ, XZY, YXZ, YZX, ZXY, ZYX");

  LocomotionRequest synth;
  synth.speed = 1.2;
  synth.gait = "hop";
  EXPECT_EQ(synth.Validate(FlagSpelling).status().message().rfind("--gait: ", 0), 0u);
  synth.gait = "walk";
  synth.max_sources = 4;
  EXPECT_EQ(synth.Validate(FieldSpelling).status().message(),
            "field 'max_sources' must be 1, 2 or 3");
  synth.max_sources = 2;
  synth.turn_rate_deg = 90.0;
  auto request = synth.Validate(FieldSpelling);
  ASSERT_TRUE(request.ok()) << request.status().ToString();
  EXPECT_NEAR(request->turn_rate, std::acos(-1.0) / 2.0, 1e-12);  // deg/s in, rad/s out
}

// Both shells hand synth the types as their users typed them; the use case normalises them as
// stored group paths are, and names a bad one in the caller's spelling.
TEST(ClipOperationRequests, SynthTypesAreNormalisedGroupPaths) {
  LocomotionRequest synth;
  synth.speed = 1.2;
  synth.types = {" /locomotion/walk/ ", "run"};
  std::string bad = "unset";
  auto request = synth.Validate(FlagSpelling, &bad);
  ASSERT_TRUE(request.ok()) << request.status().ToString();
  EXPECT_EQ(request->types, (std::vector<std::string>{"locomotion/walk", "run"}));
  EXPECT_EQ(bad, "unset");
  synth.types = {"walk", "walk/../run"};
  request = synth.Validate(FieldSpelling, &bad);
  ASSERT_FALSE(request.ok());
  EXPECT_EQ(bad, "types[1]");
  EXPECT_EQ(request.status().message(),
            "field 'types[1]': group path 'walk/../run' has a '..' segment");
  request = synth.Validate(FlagSpelling, &bad);
  ASSERT_FALSE(request.ok());
  EXPECT_EQ(request.status().message(), "--type: group path 'walk/../run' has a '..' segment");
}

class ClipOperationsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(library).value();
    GaitSpec spec;
    auto skeleton = library_->PutSkeleton(SyntheticHumanoid(spec));
    ASSERT_TRUE(skeleton.ok()) << skeleton.status().ToString();
    for (const double speed : {1.0, 1.4}) {
      spec.speed = speed;
      SyntheticGait gait = MakeGait(spec);
      gait.clip.name = speed < 1.2 ? "slow" : "fast";
      gait.clip.group = "walk";
      gait.clip.skeleton_id = *skeleton;
      ASSERT_TRUE(library_->PutClip(gait.clip).ok());
    }
  }

  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
};

TEST_F(ClipOperationsTest, EachOperationMakesItsClipAndItsFacts) {
  TransitionRequest transition{
      .from_clip = "slow", .from_frame = 40, .to_clip = "fast", .to_frame = 20, .settings = {}};
  auto made = MakeTransition(*library_, transition, FlagSpelling);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ(made->clip.description, "transition: slow@40 -> fast@20 by crossfade");
  const json facts = TransitionJson(*made);
  EXPECT_EQ(facts["from"],
            json({{"clip", "slow"}, {"clip_id", made->from.info.id}, {"frame", 40}}));
  EXPECT_EQ(facts["frames"], made->clip.frame_count());
  EXPECT_TRUE(facts["half_life"].is_null());  // a crossfade
  EXPECT_TRUE(facts["quality"]["continuity"]["finite"].get<bool>());

  auto retimed =
      RetimeStoredClip(*library_, RetimeRequest{.clip = "slow", .duration = 3.0}, FlagSpelling);
  ASSERT_TRUE(retimed.ok()) << retimed.status().ToString();
  const json retime = RetimeJson(*retimed);
  EXPECT_EQ(retime["duration"], 3.0);
  EXPECT_NEAR(retimed->clip.duration_seconds(), 3.0, 1.0 / 30.0);
  EXPECT_NEAR(retime["source_duration"].get<double>(), 6.0, 1.0 / 30.0);

  auto sampled =
      SampleStoredClip(*library_, SampleRequest{.clip = "fast", .time = 1.0}, FlagSpelling);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  const json pose = SampleJson(*sampled);
  EXPECT_EQ(pose["frame"], 30.0);
  EXPECT_EQ(pose["joints"].size(), sampled->stored.skeleton.joints.size());

  auto measured = MeasureQuality(*library_, QualityRequest{.clips = {"slow", "fast"}});
  ASSERT_TRUE(measured.ok()) << measured.status().ToString();
  const json quality = QualityJson(*measured);
  ASSERT_EQ(quality["clips"].size(), 2u);
  EXPECT_EQ(quality["clips"][1]["clip"], "fast");

  auto index = ClipIndex::Load(*library_);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  LocomotionRequest synth;
  synth.types = {"walk"};
  synth.speed = 1.2;
  synth.duration = 2.0;
  synth.name = "made";
  auto locomotion = SynthesizeLocomotion(*library_, *index, synth, FieldSpelling);
  ASSERT_TRUE(locomotion.ok()) << locomotion.status().ToString();
  EXPECT_EQ(locomotion->result.clip.name, "made");
  EXPECT_EQ(locomotion->result.clip.tags.at("synthesized"), "speed");
  EXPECT_EQ(LocomotionJson(*locomotion)["target"]["speed"], 1.2);
}

// fit_steps by search (POST /v1/blend's "search"): the walk cycle nearest the speed, among the
// types asked as group paths; a search that matches nothing is kNotFound, a bad setting is
// named.
TEST_F(ClipOperationsTest, FindGaitCycleTakesTheNearestWalkOrRunCycle) {
  auto index = ClipIndex::Load(*library_);
  ASSERT_TRUE(index.ok()) << index.status().ToString();
  auto fast = library_->FindClip("fast");
  ASSERT_TRUE(fast.ok());
  CycleSearch search{.types = {"/walk/"}, .tags = {}, .gait = "walk", .speed = 1.35};
  std::string bad;
  auto found = FindGaitCycle(*index, search, FieldSpelling, &bad);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->clip_id, fast->id);
  EXPECT_GE(found->cycle, 0);
  search.speed = 0.9;
  found = FindGaitCycle(*index, search, FieldSpelling, &bad);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_NE(found->clip_id, fast->id);  // the slow walk is nearer

  search.gait = "run";  // no stored run
  found = FindGaitCycle(*index, search, FieldSpelling, &bad);
  EXPECT_EQ(found.status().code(), StatusCode::kNotFound);
  search.gait = "";
  search.types = {"walk", "walk//slow"};
  found = FindGaitCycle(*index, search, FieldSpelling, &bad);
  EXPECT_EQ(found.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad, "types[1]");
  EXPECT_EQ(found.status().message().rfind("field 'types[1]': group path", 0), 0u)
      << found.status().message();
  search.types = {};
  search.gait = "stationary";  // a gait class, but no gait fit_steps can step
  found = FindGaitCycle(*index, search, FlagSpelling, &bad);
  EXPECT_EQ(bad, "gait");
  EXPECT_EQ(found.status().message(), "--gait: expected walk or run, found 'stationary'");
  search.gait = "walk";
  search.speed = 0.0;
  found = FindGaitCycle(*index, search, FieldSpelling, &bad);
  EXPECT_EQ(bad, "speed");
}

// POST /v1/sample and the pose blend: the same sampler as `motionkb sample`, at several times
// and over several sources.
TEST_F(ClipOperationsTest, SampleTimesAndPoseBlendsSampleAsTheSampleCommandDoes) {
  auto one = SampleStoredClip(*library_, SampleRequest{.clip = "fast", .time = 1.0}, FlagSpelling);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  auto stored = LoadStoredClip(*library_, "fast");
  ASSERT_TRUE(stored.ok());
  auto sampled = SampleTimes(
      *stored, {.times = {0.0, 1.0}, .wrap = TimeWrap::kClamp, .world = true}, FieldSpelling);
  ASSERT_TRUE(sampled.ok()) << sampled.status().ToString();
  ASSERT_EQ(sampled->poses.size(), 2u);
  EXPECT_EQ(PoseJson(sampled->poses[1]), PoseJson(one->pose));  // world positions included
  const json times = SampledTimesJson(*sampled);
  EXPECT_EQ(times["clip"], "fast");
  EXPECT_EQ(times["poses"][1]["time"], 1.0);
  EXPECT_EQ(times["poses"][0]["world_positions"].size(), one->pose.world.size());
  auto local = SampleTimes(*stored, {.times = {1.0}, .wrap = TimeWrap::kClamp, .world = false},
                           FieldSpelling);
  ASSERT_TRUE(local.ok());
  EXPECT_FALSE(SampledTimesJson(*local)["poses"][0].contains("world_positions"));
  auto nan = SampleTimes(*stored,
                         {.times = {0.0, std::numeric_limits<double>::quiet_NaN()},
                          .wrap = TimeWrap::kClamp,
                          .world = false},
                         FieldSpelling);
  EXPECT_EQ(nan.status().message(), "field 'times[1]' must be a finite number of seconds");

  // Two sources of one clip at one time: the clip is read once, the weights normalised, and
  // the blend of a pose with itself is that pose.
  PoseBlendRequest blend{.sources = {{.clip = "fast", .time = 1.0, .weight = 1.0},
                                     {.clip = "fast", .time = 1.0, .weight = 3.0}},
                         .wrap = TimeWrap::kClamp,
                         .world = true};
  std::string bad;
  auto blended = BlendStoredPoses(*library_, blend, FieldSpelling, &bad);
  ASSERT_TRUE(blended.ok()) << blended.status().ToString();
  EXPECT_EQ(blended->clips.size(), 1u);
  EXPECT_EQ(blended->weights, (std::vector<double>{0.25, 0.75}));
  for (size_t j = 0; j < one->pose.world.size(); ++j) {
    EXPECT_LT(glm::length(blended->pose.world[j].position - one->pose.world[j].position), 1e-5)
        << j;
  }
  const json view = PoseBlendJson(*blended);
  EXPECT_EQ(view["operation"], "poses");
  EXPECT_EQ(view["sources"][1]["weight"], 0.75);

  blend.sources[1].clip = "nope";
  blended = BlendStoredPoses(*library_, blend, FieldSpelling, &bad);
  EXPECT_EQ(blended.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(bad, "sources[1].clip");
  EXPECT_EQ(blended.status().message().rfind("field 'sources[1].clip': ", 0), 0u)
      << blended.status().message();
  blend.sources[1] = {.clip = "slow", .time = 0.5, .weight = 0.0};
  blend.sources[0].weight = 0.0;
  blended = BlendStoredPoses(*library_, blend, FieldSpelling, &bad);
  EXPECT_EQ(bad, "sources");
  EXPECT_EQ(blended.status().message(),
            "field 'sources': the weights sum to 0; at least one must be positive");
  blend.sources[0].weight = -1.0;
  EXPECT_FALSE(blend.Validate(FieldSpelling, &bad).ok());
  EXPECT_EQ(bad, "sources[0].weight");
  blend.sources.clear();
  EXPECT_FALSE(blend.Validate(FieldSpelling, &bad).ok());
  EXPECT_EQ(bad, "sources");
}

TEST_F(ClipOperationsTest, MissingClipsAndBadFramesAreRefused) {
  TransitionRequest transition{
      .from_clip = "slow", .from_frame = 40, .to_clip = "nope", .to_frame = 0, .settings = {}};
  auto made = MakeTransition(*library_, transition, FlagSpelling);
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kNotFound);
  transition.to_clip = "fast";
  transition.to_frame = 100000;  // outside the clip
  made = MakeTransition(*library_, transition, FlagSpelling);
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(made.status().message().find("fast"), std::string::npos) << made.status().message();
  // The settings are checked before any clip is read.
  transition.to_clip = "nope";
  transition.settings.duration = 0.0;
  std::string bad;
  made = MakeTransition(*library_, transition, FieldSpelling, &bad);
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(bad, "duration");

  auto measured = MeasureQuality(*library_, QualityRequest{.clips = {"slow", "nope"}});
  ASSERT_FALSE(measured.ok());
  EXPECT_EQ(measured.status().code(), StatusCode::kNotFound);

  auto retimed =
      RetimeStoredClip(*library_, RetimeRequest{.clip = "gone", .duration = 1.0}, FlagSpelling);
  EXPECT_EQ(retimed.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace motionkb
