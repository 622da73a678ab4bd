// docs/scene.schema.json checked by a real external validator (ajv, pinned in tests/js) against
// what the reader (app/scene_document.h) takes: every example of data/scenes/ and of
// docs/scene.md parses and validates; bad documents are refused by both; the rules only the
// reader can check pass the schema and fail the reader.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/scene_document.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// validate_json_schema.mjs with docs/scene.schema.json (tests/support/test_support.h).
bool ValidateScenes(const std::vector<std::string>& files, json* report, std::string* why) {
  return testing::ValidateJsonSchema("scene.schema.json", files, report, why);
}

std::vector<std::string> ExampleFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(testing::SourceDir() / "data" / "scenes")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

json Minimal() {
  return json::parse(R"({"characters": [
      {"name": "A", "start": {"position": [0, 0]}, "path": [{"to": [0, 3], "motion": "walk"}]},
      {"name": "B", "start": {"position": [2, 0]}, "path": [{"to": [2, 3], "motion": "walk"}]}]})");
}

TEST(SceneSchemaTest, EveryExampleParsesAndValidates) {
  std::vector<std::string> files = ExampleFiles();
  // The issue asks for these six.
  for (const char* name :
       {"l_path", "square", "arrive_together", "crossing", "meeting", "start_after"}) {
    const std::string path =
        (testing::SourceDir() / "data" / "scenes" / (std::string(name) + ".json")).string();
    EXPECT_NE(std::find(files.begin(), files.end(), path), files.end()) << path;
  }
  for (const std::string& file : files) {
    auto scene = ReadSceneFile(file);
    EXPECT_TRUE(scene.ok()) << scene.status().message();
  }
  // And every scene of docs/scene.md (a ```json block with "characters").
  std::ifstream in(testing::SourceDir() / "docs" / "scene.md");
  ASSERT_TRUE(in) << "docs/scene.md";
  std::string line, block;
  bool inside = false;
  int documents = 0;
  const testing::TempDir temp;
  while (std::getline(in, line)) {
    if (!inside && line == "```json") {
      inside = true;
      block.clear();
    } else if (inside && line == "```") {
      inside = false;
      auto scene = ParseSceneDocument(block, "docs/scene.md");
      EXPECT_TRUE(scene.ok()) << scene.status().message();
      files.push_back(temp.Write("doc" + std::to_string(documents++) + ".json", block));
    } else if (inside) {
      block += line + "\n";
    }
  }
  EXPECT_GE(documents, 1);
  json report;
  std::string why;
  if (!ValidateScenes(files, &report, &why)) GTEST_SKIP() << why;
  for (const json& file : report["files"]) EXPECT_TRUE(file["valid"].get<bool>()) << file.dump();
}

TEST(SceneSchemaTest, BadScenesAreRefusedByTheSchemaAndTheReader) {
  std::vector<std::pair<std::string, json>> cases;
  auto add = [&](const std::string& name, auto change) {
    json doc = Minimal();
    change(doc);
    cases.emplace_back(name, std::move(doc));
  };
  add("unknown_top_field", [](json& d) { d["colour"] = "red"; });
  add("unknown_stretch_field", [](json& d) { d["characters"][0]["path"][0]["arrive"] = 3; });
  add("point_of_one_number", [](json& d) { d["characters"][0]["path"][0]["to"] = {1}; });
  add("null_coordinate", [](json& d) { d["characters"][0]["start"]["position"] = {0, nullptr}; });
  add("no_motion", [](json& d) { d["characters"][0]["path"][0].erase("motion"); });
  add("no_characters", [](json& d) { d["characters"] = json::array(); });
  add("empty_path", [](json& d) { d["characters"][0]["path"] = json::array(); });
  add("zero_speed", [](json& d) { d["characters"][0]["path"][0]["speed"] = 0; });
  add("negative_wait", [](json& d) { d["characters"][0]["path"][0]["wait"] = -1; });
  add("bad_end", [](json& d) { d["characters"][0]["end"] = "halt"; });
  add("fractional_priority", [](json& d) { d["characters"][0]["priority"] = 0.5; });
  add("state_and_position", [](json& d) {
    d["characters"][0]["start"]["state"] = {{"time", 0}, {"position", {0, 0}}, {"heading_deg", 0}};
  });
  add("two_constraints_in_one", [](json& d) {
    d["sync"] = {
        {{"meet", {{"characters", {"A", "B"}}, {"at", {1, 3}}}},
         {"start_after", {{"character", "B"}, {"after", {{"character", "A"}, {"waypoint", 0}}}}}}};
  });
  add("meet_of_one", [](json& d) {
    d["sync"] = {{{"meet", {{"characters", {"A"}}, {"at", {1, 3}}}}}};
  });
  add("fps_too_high", [](json& d) { d["fps"] = 1000; });
  std::vector<std::string> files;
  const testing::TempDir temp;
  for (const auto& [name, doc] : cases) {
    auto scene = SceneFromJson(doc, name);
    EXPECT_FALSE(scene.ok()) << name << ": the reader accepted it";
    files.push_back(temp.Write(name + ".json", doc.dump(2)));
  }
  json report;
  std::string why;
  if (!ValidateScenes(files, &report, &why)) GTEST_SKIP() << why;
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_FALSE(report["files"][i]["valid"].get<bool>())
        << cases[i].first << ": the schema accepted it";
  }
}

TEST(SceneSchemaTest, RulesOnlyTheReaderChecks) {
  std::vector<std::pair<std::string, json>> cases;
  auto add = [&](const std::string& name, auto change) {
    json doc = Minimal();
    change(doc);
    cases.emplace_back(name, std::move(doc));
  };
  add("duplicate_names", [](json& d) { d["characters"][1]["name"] = "A"; });
  add("zero_length_stretch", [](json& d) { d["characters"][0]["path"][0]["to"] = {0, 0}; });
  add("arrive_at_going_back", [](json& d) {
    d["characters"][0]["path"][0]["arrive_at"] = 5;
    d["characters"][0]["path"].push_back({{"to", {0, 6}}, {"motion", "walk"}, {"arrive_at", 4}});
  });
  add("unknown_character_in_sync", [](json& d) {
    d["sync"] = {
        {{"start_after", {{"character", "C"}, {"after", {{"character", "A"}, {"waypoint", 0}}}}}}};
  });
  add("unknown_waypoint_in_sync", [](json& d) {
    d["sync"] = {
        {{"arrive_together",
          {{{"character", "A"}, {"waypoint", 0}}, {{"character", "B"}, {"waypoint", 4}}}}}};
  });
  add("speed_and_arrive_at", [](json& d) {
    d["characters"][0]["path"][0]["speed"] = 1.0;
    d["characters"][0]["path"][0]["arrive_at"] = 3.0;
  });
  add("a_name_with_a_slash", [](json& d) { d["characters"][0]["name"] = "A/B"; });
  std::vector<std::string> files;
  const testing::TempDir temp;
  for (const auto& [name, doc] : cases) {
    EXPECT_FALSE(SceneFromJson(doc, name).ok()) << name << ": the reader accepted it";
    files.push_back(temp.Write(name + ".json", doc.dump(2)));
  }
  json report;
  std::string why;
  if (!ValidateScenes(files, &report, &why)) GTEST_SKIP() << why;
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(report["files"][i]["valid"].get<bool>())
        << cases[i].first << " " << report["files"][i].dump();
  }
}

}  // namespace
}  // namespace motionkb
