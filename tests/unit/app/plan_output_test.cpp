// A plan's report and outputs (app/plan_views.h, app/plan_output.h) over a PlanResult built by
// hand from generated clips, read back with our own readers: frame counts, fps and names.

#include "app/plan_output.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "app/plan_views.h"
#include "app/scene_document.h"
#include "base/angles.h"
#include "base/file_bytes.h"
#include "importers/bvh_reader.h"
#include "importers/gltf_reader.h"
#include "importers/json_clip.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

CharacterPlan Character(const std::string& name, const testing::GaitSpec& spec) {
  testing::SyntheticGait gait = testing::MakeGait(spec);
  CharacterPlan plan;
  plan.name = name;
  plan.skeleton = gait.skeleton;
  plan.clip = gait.clip;
  plan.clip.name = "baked";  // the outputs name it after the character
  plan.segments.push_back({.kind = "cycle",
                           .motion = "walk",
                           .first_frame = 0,
                           .last_frame = plan.clip.frame_count() - 1,
                           .clip_ids = {3, 4},
                           .weights = {0.75, 0.25},
                           .speed = spec.speed});
  plan.schedule.name = name;
  plan.schedule.start_moving = 0.5;
  plan.schedule.stretches.push_back(
      {.depart = 0.5, .arrive = 2.5, .leave = 2.5, .speed = 1.3, .length = 2.6, .stops = true});
  plan.schedule.adjustments.push_back("waits 0.5 s at the start for B");
  for (int s = 0; s <= static_cast<int>(spec.seconds); ++s) {
    CharacterState state;
    state.time = s;
    state.position = {0.0, spec.speed * s};
    state.heading = Radians(10.0 * s);
    state.velocity = {0.0, spec.speed};
    state.motion = "walk";
    state.clip_id = 3;
    state.phase = 0.125 * s;
    state.stretch = 0;
    plan.states.push_back(state);
  }
  plan.waypoints.push_back(
      {.waypoint = 0, .asked_time = 2.0, .achieved_time = 2.0333, .closest_distance = 0.04});
  plan.waypoints.push_back(
      {.waypoint = 1, .asked_time = -1.0, .achieved_time = 4.0, .closest_distance = 0.02});
  plan.mean_deviation = 0.01;
  plan.max_deviation = 0.05;
  plan.stopped = true;
  plan.skate.contacts = 6;
  plan.skate.mean_cm = 0.4;
  plan.skate.max_cm = 1.1;
  plan.skate.p95_cm = 1.0;
  plan.worst_source_skate_cm = 0.9;
  return plan;
}

PlanResult TwoCharacters() {
  PlanResult result;
  result.fps = 30.0;
  result.characters.push_back(Character("A", {.speed = 1.3, .seconds = 3.0}));
  result.characters.push_back(
      Character("B b", {.run = true, .speed = 3.0, .cadence = 160.0, .seconds = 2.0}));
  result.pairs.push_back({.a = "A", .b = "B b", .closest = 1.75, .time = 1.5});
  result.sync_errors.push_back("arrive_together A:0 B b:0: spread 0.033 s (1 frame)");
  result.warnings.push_back("B b: no stand motion; the start pose is held");
  return result;
}

TEST(PlanViewsTest, TheReportSpellsEveryMeasure) {
  const PlanResult result = TwoCharacters();
  const json report = PlanReportJson(result);
  EXPECT_EQ(report["fps"], 30.0);
  ASSERT_EQ(report["characters"].size(), 2u);
  const json& a = report["characters"][0];
  EXPECT_EQ(a["name"], "A");
  EXPECT_EQ(a["frames"], result.characters[0].clip.frame_count());
  EXPECT_NEAR(a["duration"].get<double>(), (result.characters[0].clip.frame_count() - 1) / 30.0,
              1e-12);
  EXPECT_EQ(a["start_moving"], 0.5);
  EXPECT_EQ(a["segments"][0]["kind"], "cycle");
  EXPECT_EQ(a["segments"][0]["clip_ids"], json({3, 4}));
  EXPECT_EQ(a["segments"][0]["weights"], json({0.75, 0.25}));
  EXPECT_EQ(a["schedule"]["stretches"][0]["stops"], true);
  EXPECT_EQ(a["schedule"]["adjustments"][0], "waits 0.5 s at the start for B");
  // A waypoint asked at a time has its error; one not asked has nulls.
  EXPECT_EQ(a["waypoints"][0]["asked_time"], 2.0);
  EXPECT_NEAR(a["waypoints"][0]["time_error"].get<double>(), 0.0333, 1e-12);
  EXPECT_TRUE(a["waypoints"][1]["asked_time"].is_null());
  EXPECT_TRUE(a["waypoints"][1]["time_error"].is_null());
  EXPECT_EQ(a["waypoints"][1]["closest_distance"], 0.02);
  EXPECT_EQ(a["deviation"]["mean"], 0.01);
  EXPECT_EQ(a["deviation"]["max"], 0.05);
  EXPECT_EQ(a["end"]["stopped"], true);
  EXPECT_EQ(a["end"]["time"], 3.0);
  EXPECT_NEAR(a["end"]["heading_deg"].get<double>(), 30.0, 1e-9);
  EXPECT_EQ(a["skate"]["contacts"], 6);
  EXPECT_EQ(a["skate"]["worst_source_cm"], 0.9);
  EXPECT_TRUE(a["viewer"].contains("facing_vs_travel_deg"));
  ASSERT_EQ(a["states"].size(), 4u);
  EXPECT_NEAR(a["states"][2]["heading_deg"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(a["states"][2]["position"], json({0.0, 2.6}));
  EXPECT_EQ(report["pairs"][0]["characters"], json({"A", "B b"}));
  EXPECT_EQ(report["pairs"][0]["closest"], 1.75);
  EXPECT_EQ(report["sync"].size(), 1u);
  EXPECT_EQ(report["warnings"][0], "B b: no stand motion; the start pose is held");
}

TEST(PlanViewsTest, AReportedStateStartsANewScene) {
  const PlanResult result = TwoCharacters();
  const CharacterState& state = result.characters[0].states[2];
  json doc = {{"characters",
               {{{"name", "A"},
                 {"start", {{"state", CharacterStateJson(state)}}},
                 {"path", {{{"to", {0, 6}}, {"motion", "walk"}}}}}}}};
  auto scene = SceneFromJson(doc, "replan");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const SceneCharacter& c = scene->characters[0];
  ASSERT_TRUE(c.from_state);
  EXPECT_EQ(c.from_state->time, state.time);
  EXPECT_EQ(c.from_state->position, state.position);
  EXPECT_NEAR(c.from_state->heading, state.heading, 1e-12);
  EXPECT_EQ(c.from_state->velocity, state.velocity);
  EXPECT_EQ(c.from_state->motion, state.motion);
  EXPECT_EQ(c.from_state->clip_id, state.clip_id);
  EXPECT_EQ(c.from_state->phase, state.phase);
  EXPECT_EQ(c.from_state->stretch, state.stretch);
  EXPECT_EQ(c.start_position, state.position);
  EXPECT_EQ(c.start_time, state.time);
}

TEST(PlanOutputTest, FormatsByNameAndByPath) {
  EXPECT_EQ(ParsePlanFormat("glb"), PlanFormat::kGlb);
  EXPECT_EQ(ParsePlanFormat("bvh"), PlanFormat::kBvh);
  EXPECT_FALSE(ParsePlanFormat("csv"));
  EXPECT_EQ(PlanFormatOfPath("out/scene.GLB"), PlanFormat::kGlb);
  EXPECT_EQ(PlanFormatOfPath("scene.gltf"), PlanFormat::kGltf);
  EXPECT_EQ(PlanFormatOfPath("scene.json"), PlanFormat::kJson);
  EXPECT_EQ(PlanFormatOfPath("out/bvh"), PlanFormat::kBvh);
}

TEST(PlanOutputTest, GltfHoldsEveryCharacterByName) {
  const PlanResult result = TwoCharacters();
  const testing::TempDir temp;
  for (PlanFormat format : {PlanFormat::kGlb, PlanFormat::kGltf}) {
    const std::string path = temp.File(format == PlanFormat::kGlb ? "plan.glb" : "plan.gltf");
    auto written = WritePlanOutput(result, {.path = path, .format = format});
    ASSERT_TRUE(written.ok()) << written.status().message();
    EXPECT_EQ(*written, std::vector<std::string>{path});
    auto characters = ReadGltfCharacters(path);
    ASSERT_TRUE(characters.ok()) << characters.status().message();
    ASSERT_EQ(characters->size(), 2u) << path;
    for (size_t c = 0; c < 2; ++c) {
      const ImportedMotions& read = (*characters)[c];
      EXPECT_EQ(read.skeleton.name, result.characters[c].name) << path;
      ASSERT_EQ(read.clips.size(), 1u);
      EXPECT_EQ(read.clips[0].name, result.characters[c].name) << path;
      EXPECT_EQ(read.clips[0].frame_count(), result.characters[c].clip.frame_count()) << path;
      EXPECT_EQ(read.clips[0].fps, 30.0) << path;
      EXPECT_EQ(read.skeleton.joint_count(), result.characters[c].skeleton.joint_count());
    }
  }
}

TEST(PlanOutputTest, BvhWritesAFilePerCharacterAtTheScenesFps) {
  PlanResult result = TwoCharacters();
  result.fps = 25.0;  // the scene's fps is the files' (the clips were made at 30)
  const testing::TempDir temp;
  const std::string dir = temp.File("bvh/out");  // made when missing
  auto written = WritePlanOutput(result, {.path = dir, .format = PlanFormat::kBvh});
  ASSERT_TRUE(written.ok()) << written.status().message();
  ASSERT_EQ(written->size(), 2u);
  EXPECT_EQ((*written)[0], (fs::path(dir) / "A.bvh").string());
  EXPECT_EQ((*written)[1], (fs::path(dir) / "B b.bvh").string());
  for (size_t c = 0; c < 2; ++c) {
    BvhReader reader;
    BvhImportOptions metres;
    metres.scale = 1.0f;
    auto motion = reader.ReadFile((*written)[c], metres);
    ASSERT_TRUE(motion.ok()) << motion.status().message();
    const Clip& original = result.characters[c].clip;
    EXPECT_EQ(motion->clip.frame_count(), original.frame_count());
    EXPECT_NEAR(motion->clip.fps, 25.0, 1e-4);
    EXPECT_EQ(motion->skeleton.joint_count(), result.characters[c].skeleton.joint_count());
    // World positions: the root where the plan put it, first and last frame.
    for (int f : {0, original.frame_count() - 1}) {
      EXPECT_NEAR(glm::length(motion->clip.root_positions[static_cast<size_t>(f)] -
                              original.root_positions[static_cast<size_t>(f)]),
                  0.0, 1e-4)
          << "frame " << f;
    }
  }
}

TEST(PlanOutputTest, JsonHoldsTheReportAndEveryCharactersFrames) {
  const PlanResult result = TwoCharacters();
  const testing::TempDir temp;
  const std::string path = temp.File("plan.json");
  auto written = WritePlanOutput(result, {.path = path, .format = PlanFormat::kJson});
  ASSERT_TRUE(written.ok()) << written.status().message();
  auto bytes = ReadFileBytes(path);
  ASSERT_TRUE(bytes.ok());
  const json document = json::parse(*bytes);
  EXPECT_EQ(document["report"], json::parse(PlanReportJson(result).dump()));
  ASSERT_EQ(document["clips"].size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    auto clip = ParseJsonClip(document["clips"][c].dump(), "clip");
    ASSERT_TRUE(clip.ok()) << clip.status().message();
    ASSERT_TRUE(clip->clip);
    EXPECT_EQ(clip->clip->name, result.characters[c].name);
    EXPECT_EQ(clip->clip->fps, 30.0);
    EXPECT_EQ(clip->clip->frame_count(), result.characters[c].clip.frame_count());
    // The dense form reads back bit-identical.
    EXPECT_EQ(clip->clip->root_positions, result.characters[c].clip.root_positions);
  }
}

TEST(PlanOutputTest, NothingToWriteIsRefused) {
  const testing::TempDir temp;
  PlanResult empty;
  auto written = WritePlanOutput(empty, {.path = temp.File("x.glb")});
  ASSERT_FALSE(written.ok());
  EXPECT_EQ(written.status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(temp.File("x.glb")));
  PlanResult result = TwoCharacters();
  result.characters[1].clip = Clip{};
  written = WritePlanOutput(result, {.path = temp.File("bvh"), .format = PlanFormat::kBvh});
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.status().message().find("B b has no frames"), std::string::npos);
  EXPECT_FALSE(fs::exists(temp.File("bvh/A.bvh")));  // nothing half written
  written = WritePlanOutput(TwoCharacters(), {.path = ""});
  EXPECT_FALSE(written.ok());
}

}  // namespace
}  // namespace motionkb
