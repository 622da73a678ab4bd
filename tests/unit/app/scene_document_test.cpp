// The scene document (app/scene_document.h, docs/scene.md): what it reads, and every bad scene
// refused with the field named as the document spells it.

#include "app/scene_document.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "base/angles.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;

// The issue's example scene (two characters so that every sync constraint can name both).
json Example() {
  return json::parse(R"({
    "fps": 30,
    "characters": [
      { "name": "A",
        "motions": {"tags": {"style": "normal"}},
        "start": {"position": [0, 0], "heading_deg": 0, "time": 0},
        "path": [ {"to": [1, 4], "motion": "walk"},
                  {"to": [-2, 7], "motion": "walk", "arrive_at": 7.2},
                  {"to": [-2, 14], "motion": "run", "speed": 3.0, "wait": 2.0, "face_deg": 90} ],
        "end": "stop",
        "priority": 1 },
      { "name": "B",
        "stand": "idle",
        "start": {"position": [5, 0], "time": 1.5},
        "path": [ {"to": [5, 6], "motion": "walk"} ],
        "end": "continue" } ],
    "sync": [ {"arrive_together": [{"character": "A", "waypoint": 1}, {"character": "B", "waypoint": 0}]},
              {"meet": {"characters": ["A", "B"], "at": [3, -2], "distance": 1.2}},
              {"start_after": {"character": "B", "after": {"character": "A", "waypoint": 0}}} ] })");
}

// The message of parsing `doc`, which must fail with kInvalidArgument.
std::string Refusal(const json& doc, std::string* field = nullptr) {
  auto scene = SceneFromJson(doc, "scene.json", {}, field);
  EXPECT_FALSE(scene.ok()) << doc.dump();
  if (scene.ok()) return "";
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument) << scene.status().message();
  return scene.status().message();
}

TEST(SceneDocumentTest, ReadsEveryFieldOfTheExample) {
  auto scene = ParseSceneDocument(Example().dump(2), "scene.json");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  EXPECT_EQ(scene->fps, 30.0);
  ASSERT_EQ(scene->characters.size(), 2u);
  const SceneCharacter& a = scene->characters[0];
  EXPECT_EQ(a.name, "A");
  ASSERT_EQ(a.tags.size(), 1u);
  EXPECT_EQ(a.tags[0].key, "style");
  EXPECT_EQ(a.tags[0].value, "normal");
  EXPECT_EQ(a.end, SceneCharacter::End::kStop);
  EXPECT_EQ(a.priority, 1);
  ASSERT_EQ(a.path.size(), 3u);
  EXPECT_EQ(a.path[0].to, glm::dvec2(1, 4));
  EXPECT_EQ(a.path[0].motion, "walk");
  EXPECT_FALSE(a.path[0].speed || a.path[0].arrive_at || a.path[0].face);
  EXPECT_EQ(a.path[1].arrive_at, 7.2);
  EXPECT_EQ(a.path[2].motion, "run");
  EXPECT_EQ(a.path[2].speed, 3.0);
  EXPECT_EQ(a.path[2].wait, 2.0);
  ASSERT_TRUE(a.path[2].face);
  EXPECT_NEAR(*a.path[2].face, kPi / 2, 1e-12);  // degrees in the document, radians inside

  const SceneCharacter& b = scene->characters[1];
  EXPECT_EQ(b.stand, "idle");
  EXPECT_EQ(b.start_time, 1.5);
  EXPECT_EQ(b.end, SceneCharacter::End::kContinue);
  EXPECT_EQ(b.priority, 0);
  // No heading: it faces its first point, straight ahead along +z (heading atan2(x, z) = 0).
  EXPECT_NEAR(b.start_heading, 0.0, 1e-12);

  ASSERT_EQ(scene->sync.size(), 3u);
  const auto& together = std::get<ArriveTogether>(scene->sync[0]);
  ASSERT_EQ(together.waypoints.size(), 2u);
  EXPECT_EQ(together.waypoints[1].character, "B");
  EXPECT_EQ(together.waypoints[0].waypoint, 1);
  const auto& meet = std::get<Meet>(scene->sync[1]);
  EXPECT_EQ(meet.characters[1], "B");
  EXPECT_EQ(meet.at, glm::dvec2(3, -2));
  EXPECT_EQ(meet.distance, 1.2);
  const auto& after = std::get<StartAfter>(scene->sync[2]);
  EXPECT_EQ(after.character, "B");
  EXPECT_EQ(after.after.character, "A");
  EXPECT_EQ(after.after.waypoint, 0);
}

TEST(SceneDocumentTest, DefaultsAndTheHeadingTowardTheFirstPoint) {
  json doc = {{"characters",
               {{{"name", "solo"},
                 {"start", {{"position", {0, 0}}}},
                 {"path", {{{"to", {3, 0}}, {"motion", "walk"}}}}}}}};
  auto scene = SceneFromJson(doc, "s");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  EXPECT_EQ(scene->fps, 30.0);
  EXPECT_TRUE(scene->sync.empty());
  const SceneCharacter& c = scene->characters[0];
  EXPECT_NEAR(c.start_heading, kPi / 2, 1e-12);  // toward +x: a quarter turn left of +z
  EXPECT_EQ(c.end, SceneCharacter::End::kStop);
  EXPECT_EQ(c.start_time, 0.0);
  EXPECT_EQ(c.path[0].wait, 0.0);
}

TEST(SceneDocumentTest, StartsFromAReportedState) {
  json doc = Example();
  doc["characters"][1]["start"] = {{"state",
                                    {{"time", 4.0},
                                     {"position", {5, 1}},
                                     {"heading_deg", -90},
                                     {"velocity", {0, 1.2}},
                                     {"motion", "walk"},
                                     {"clip_id", 7},
                                     {"phase", 0.25},
                                     {"stretch", 0}}}};
  doc["sync"].erase(2);  // B no longer starts after A
  auto scene = SceneFromJson(doc, "s");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const SceneCharacter& b = scene->characters[1];
  ASSERT_TRUE(b.from_state);
  EXPECT_EQ(b.start_position, glm::dvec2(5, 1));
  EXPECT_EQ(b.start_time, 4.0);
  EXPECT_NEAR(b.start_heading, -kPi / 2, 1e-12);
  EXPECT_EQ(b.from_state->velocity, glm::dvec2(0, 1.2));
  EXPECT_EQ(b.from_state->clip_id, 7);
  EXPECT_EQ(b.from_state->phase, 0.25);
  EXPECT_EQ(b.from_state->motion, "walk");

  doc["characters"][1]["start"]["position"] = {5, 1};
  EXPECT_NE(Refusal(doc).find("characters[1].start.state: give the state alone"),
            std::string::npos);
  doc["characters"][1]["start"].erase("position");
  doc["characters"][1]["start"]["state"]["phase"] = 1.0;
  EXPECT_NE(Refusal(doc).find("characters[1].start.state.phase: expected a gait phase in [0, 1)"),
            std::string::npos);
}

TEST(SceneDocumentTest, SyntaxErrorsNameTheLineAndColumn) {
  auto scene = ParseSceneDocument("{\n  \"fps\": 30,\n  \"characters\": [}\n", "bad.json");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(scene.status().message().rfind("bad.json:3:18: JSON syntax error:", 0), 0u)
      << scene.status().message();
  // NaN is not JSON: a syntax error where it stands.
  scene = ParseSceneDocument(R"({"characters": [{"name": "A", "start": {"position": [NaN, 0]}}]})",
                             "nan.json");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().message().rfind("nan.json:1:", 0), 0u) << scene.status().message();
  // A number beyond double's range.
  scene = ParseSceneDocument(R"({"fps": 1e400, "characters": []})", "big.json");
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("big.json: JSON number error"), std::string::npos)
      << scene.status().message();
}

TEST(SceneDocumentTest, UnknownFieldsAreRefusedByName) {
  json doc = Example();
  doc["colour"] = "red";
  EXPECT_NE(Refusal(doc).find("scene.json: colour: unknown field (expected fps, characters, sync"),
            std::string::npos);
  doc = Example();
  doc["characters"][1]["speed"] = 1.0;
  std::string field;
  EXPECT_NE(Refusal(doc, &field).find("characters[1].speed: unknown field"), std::string::npos);
  EXPECT_EQ(field, "characters[1].speed");
  doc = Example();
  doc["characters"][0]["path"][2]["arrive"] = 9;
  EXPECT_NE(Refusal(doc).find("characters[0].path[2].arrive: unknown field"), std::string::npos);
  doc = Example();
  doc["sync"][1]["meet"]["facing"] = true;
  EXPECT_NE(Refusal(doc).find("sync[1].meet.facing: unknown field"), std::string::npos);
  doc = Example();
  doc["characters"][0]["start"]["heading"] = 0;
  EXPECT_NE(Refusal(doc).find("characters[0].start.heading: unknown field"), std::string::npos);
}

TEST(SceneDocumentTest, BadCoordinatesNameTheField) {
  for (const json& bad : {json::array({1}), json::array({1, nullptr}), json("1, 4"),
                          json::array({1, 2, 3}), json::array({"1", 4})}) {
    json doc = Example();
    doc["characters"][1]["path"][0]["to"] = bad;
    std::string field;
    const std::string message = Refusal(doc, &field);
    EXPECT_NE(message.find("scene.json: characters[1].path[0].to: expected [x, z]"),
              std::string::npos)
        << message;
    EXPECT_EQ(field, "characters[1].path[0].to");
  }
  json doc = Example();
  doc["characters"][0]["path"][1].erase("to");
  EXPECT_NE(Refusal(doc).find("characters[0].path[1].to: missing"), std::string::npos);
  doc = Example();
  doc["characters"][0]["start"].erase("position");
  EXPECT_NE(Refusal(doc).find("characters[0].start.position: missing"), std::string::npos);
  doc = Example();
  doc["sync"][1]["meet"]["at"] = {3};
  EXPECT_NE(Refusal(doc).find("sync[1].meet.at: expected [x, z]"), std::string::npos);
}

TEST(SceneDocumentTest, WhatTheSceneItselfRefuses) {
  struct Case {
    const char* why;
    json doc;
    const char* message;  // must appear in the error
    const char* field;
  };
  std::vector<Case> cases;
  auto add = [&](const char* why, auto change, const char* message, const char* field) {
    json doc = Example();
    change(doc);
    cases.push_back({why, std::move(doc), message, field});
  };
  add(
      "duplicate names", [](json& d) { d["characters"][1]["name"] = "A"; },
      "characters[1].name: 'A' is already the name of characters[0]", "characters[1].name");
  add(
      "a name that cannot name a file", [](json& d) { d["characters"][1]["name"] = "B/C"; },
      "(a character's name names its clip and its file)", "characters[1].name");
  add(
      "zero-length stretch",
      [](json& d) {
        d["characters"][0]["path"][1]["to"] = {1, 4};
      },
      "characters[0].path[1].to: the stretch from [1, 4] to [1, 4] has no length",
      "characters[0].path[1].to");
  add(
      "zero-length first stretch",
      [](json& d) {
        d["characters"][1]["path"][0]["to"] = {5, 0};
      },
      "characters[1].path[0].to: the stretch from [5, 0] to [5, 0] has no length",
      "characters[1].path[0].to");
  add(
      "arrive_at going back", [](json& d) { d["characters"][0]["path"][0]["arrive_at"] = 8.0; },
      "characters[0].path[1].arrive_at: 7.2 s is not after path[0].arrive_at (8 s)",
      "characters[0].path[1].arrive_at");
  add(
      "arrive_at inside a wait",
      [](json& d) {
        d["characters"][0]["path"][0]["arrive_at"] = 6.0;
        d["characters"][0]["path"][0]["wait"] = 1.5;
      },
      "7.2 s is not after path[0].arrive_at plus the waits after it (7.5 s)",
      "characters[0].path[1].arrive_at");
  add(
      "arrive_at before the start", [](json& d) { d["characters"][1]["path"][0]["arrive_at"] = 1; },
      "characters[1].path[0].arrive_at: 1 s is not after the start time (1.5 s)",
      "characters[1].path[0].arrive_at");
  add(
      "speed and arrive_at", [](json& d) { d["characters"][0]["path"][1]["speed"] = 1.0; },
      "characters[0].path[1]: give speed or arrive_at, not both", "characters[0].path[1]");
  add(
      "unknown character in sync",
      [](json& d) { d["sync"][0]["arrive_together"][1]["character"] = "C"; },
      "sync[0].arrive_together[1].character: no character is named 'C'",
      "sync[0].arrive_together[1].character");
  add(
      "unknown waypoint in sync",
      [](json& d) { d["sync"][2]["start_after"]["after"]["waypoint"] = 3; },
      "sync[2].start_after.after.waypoint: 3 is not one of A's waypoints (0..2)",
      "sync[2].start_after.after.waypoint");
  add(
      "meet with itself",
      [](json& d) {
        d["sync"][1]["meet"]["characters"] = {"A", "A"};
      },
      "sync[1].meet.characters: a character cannot meet itself", "sync[1].meet.characters");
  add(
      "one waypoint arrives together", [](json& d) { d["sync"][0]["arrive_together"].erase(1); },
      "sync[0].arrive_together: expected two or more waypoints", "sync[0].arrive_together");
  add(
      "start after itself",
      [](json& d) { d["sync"][2]["start_after"]["after"]["character"] = "B"; },
      "sync[2].start_after.after.character: a character cannot start after its own waypoint",
      "sync[2].start_after.after.character");
  add(
      "two constraints in one",
      [](json& d) { d["sync"][1]["start_after"] = d["sync"][2]["start_after"]; },
      "sync[1]: expected exactly one of arrive_together, meet or start_after", "sync[1]");
  add(
      "no path", [](json& d) { d["characters"][1]["path"] = json::array(); },
      "characters[1].path: a character needs at least one stretch", "characters[1].path");
  add(
      "no characters",
      [](json& d) {
        d["characters"] = json::array();
        d.erase("sync");
      },
      "characters: a scene needs at least one character", "characters");
  add(
      "fps too high", [](json& d) { d["fps"] = 1000; }, "fps: 1000 is not in (0, 240]", "fps");
  add(
      "fps zero", [](json& d) { d["fps"] = 0; }, "fps: expected a number above 0", "fps");
  add(
      "negative wait", [](json& d) { d["characters"][0]["path"][0]["wait"] = -1; },
      "characters[0].path[0].wait: expected a time >= 0 s", "characters[0].path[0].wait");
  add(
      "zero speed", [](json& d) { d["characters"][0]["path"][2]["speed"] = 0; },
      "characters[0].path[2].speed: expected a number above 0", "characters[0].path[2].speed");
  add(
      "empty motion", [](json& d) { d["characters"][0]["path"][0]["motion"] = ""; },
      "characters[0].path[0].motion: a stretch needs a motion type",
      "characters[0].path[0].motion");
  add(
      "bad end", [](json& d) { d["characters"][0]["end"] = "halt"; },
      "characters[0].end: expected \"stop\" or \"continue\", found \"halt\"", "characters[0].end");
  add(
      "fractional priority", [](json& d) { d["characters"][0]["priority"] = 1.5; },
      "characters[0].priority: expected a whole number", "characters[0].priority");
  add(
      "tag not a string", [](json& d) { d["characters"][0]["motions"]["tags"]["style"] = 3; },
      "characters[0].motions.tags.style: expected a string", "characters[0].motions.tags.style");
  add(
      "a skeleton to retarget to", [](json& d) { d["characters"][1]["skeleton"] = "robot"; },
      "characters[1].skeleton: a character plays the library's own skeletons; retargeting a "
      "scene onto another skeleton is issue 17",
      "characters[1].skeleton");
  for (const Case& c : cases) {
    std::string field = "unset";
    const std::string message = Refusal(c.doc, &field);
    EXPECT_NE(message.find(c.message), std::string::npos) << c.why << ": " << message;
    EXPECT_EQ(message.rfind("scene.json: ", 0), 0u) << c.why << ": " << message;
    EXPECT_EQ(field, c.field) << c.why << ": " << message;
  }
}

TEST(SceneDocumentTest, SizeLimits) {
  SceneLimits limits;
  limits.max_characters = 1;
  auto scene = SceneFromJson(Example(), "s", limits);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("characters: 2 is above the limit of 1"),
            std::string::npos)
      << scene.status().message();
  limits = {};
  limits.max_stretches = 3;
  scene = SceneFromJson(Example(), "s", limits);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("stretches over every path: 4 is above the limit of 3"),
            std::string::npos)
      << scene.status().message();
  limits = {};
  limits.max_sync = 2;
  scene = SceneFromJson(Example(), "s", limits);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("sync: sync constraints: 3 is above the limit of 2"),
            std::string::npos)
      << scene.status().message();
  limits = {};
  limits.max_bytes = 100;
  scene = ParseSceneDocument(Example().dump(), "s.json", limits);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("is above the limit of 100 bytes"), std::string::npos)
      << scene.status().message();
}

TEST(SceneDocumentTest, ReadsAFileAndNamesItInErrors) {
  testing::TempDir temp;
  json doc = Example();
  const std::string good = temp.Write("good.json", doc.dump());
  EXPECT_TRUE(ReadSceneFile(good).ok());
  doc["characters"][0]["path"][0]["to"] = {1};
  const std::string bad = temp.Write("bad.json", doc.dump());
  auto scene = ReadSceneFile(bad);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().message().rfind(bad + ": characters[0].path[0].to:", 0), 0u)
      << scene.status().message();
  scene = ReadSceneFile(temp.File("missing.json"));
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace motionkb
