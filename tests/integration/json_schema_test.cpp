// docs/json-clip.schema.json checked by a real external validator (ajv, pinned in tests/js):
// what our writer exports validates, and invalid documents are rejected by both the schema and
// our reader. Documents only the reader can reject (rules a schema cannot state) are listed too.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "exporters/json_clip_writer.h"
#include "importers/bvh_reader.h"
#include "importers/json_clip.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// validate_json_schema.mjs with docs/json-clip.schema.json (tests/support/test_support.h).
bool ValidateWithAjv(const std::vector<std::string>& files, json* report, std::string* why) {
  return testing::ValidateJsonSchema("json-clip.schema.json", files, report, why);
}

json Skeleton3() {
  return {{"name", "small"},
          {"joints",
           {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.95, 0}}},
            {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.2, 0}}},
            {{"name", "LeftLeg"},
             {"parent", "Hips"},
             {"offset", {0.1, -0.05, 0}},
             {"limits",
              {{"order", "XYZ"}, {"min_deg", {-120, -40, -45}}, {"max_deg", {30, 40, 30}}}}}}}};
}

json Dense() {
  return {{"format", "motionkb-clip"},
          {"version", 1},
          {"name", "walk"},
          {"fps", 30},
          {"skeleton", Skeleton3()},
          {"frames",
           {{"root_positions", {{0, 0.95, 0}, {0.05, 0.95, 0}}},
            {"rotations",
             {{{0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}},
              {{0, 0, 0, 1}, {0.6, 0, 0, 0.8}, {0, 0, 0, 1}}}}}}};
}

json Keys() {
  json doc = Dense();
  doc.erase("frames");
  doc["keys"] = {{"duration", 1.0},
                 {"joints",
                  {{"LeftLeg",
                    {{"order", "XYZ"},
                     {"keys",
                      {{{"t", 0}, {"euler_deg", {0, 0, 0}}},
                       {{"t", 0.5}, {"euler_deg", {20, 0, 0}}},
                       {{"t", 1}, {"rotation", {0, 0, 0, 1}}}}}}}}}};
  return doc;
}

class JsonSchemaTest : public ::testing::Test {
 protected:
  std::string Put(const std::string& name, const std::string& text) {
    files_.push_back(temp_.Write(name, text));
    return files_.back();
  }
  testing::TempDir temp_;
  std::vector<std::string> files_;
};

TEST_F(JsonSchemaTest, ExportedDocumentsValidate) {
  testing::SyntheticGait gait = testing::MakeGait({.seconds = 0.5});
  gait.skeleton.joints[2].limits =
      JointLimits{EulerOrder::kZXY, {-0.5f, -1.0f, -0.2f}, {0.5f, 1.0f, 0.2f}};
  gait.clip.name = "synthetic walk";
  gait.clip.tags = {{"gait", "walk"}, {"bare", ""}};
  gait.clip.description = "made by tests/synthetic_gait";
  gait.clip.translations.assign(gait.clip.rotations.size(), glm::vec3(0.0f, 0.01f, -0.0f));
  std::string text;
  ASSERT_TRUE(WriteJsonClip(gait.skeleton, gait.clip, {}, text).ok());
  Put("dense.json", text);
  ASSERT_TRUE(WriteJsonClip(gait.skeleton, gait.clip, {.skeleton_reference = "#3"}, text).ok());
  Put("dense_reference.json", text);
  ASSERT_TRUE(WriteJsonSkeleton(gait.skeleton, text).ok());
  Put("synthetic.skeleton.json", text);

  KeyframeClip keys;
  keys.name = "authored";
  keys.fps = 24.0;
  keys.duration = 2.0;
  keys.loop = true;
  keys.root_keys = {{0.0, {0.0f, 0.9f, 0.0f}}, {2.0, {1.0f, 0.9f, 0.0f}}};
  keys.rotation_keys.resize(gait.skeleton.joints.size());
  keys.rotation_keys[1] = {{0.0, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)},
                           {1.0, glm::normalize(glm::quat(0.9f, 0.1f, 0.0f, 0.0f))},
                           {2.0, glm::quat(1.0f, 0.0f, 0.0f, 0.0f)}};
  ASSERT_TRUE(WriteJsonKeyframeClip(gait.skeleton, keys, {}, text).ok());
  Put("keys.json", text);
  ASSERT_TRUE(WriteJsonKeyframeClip(gait.skeleton, keys,
                                    {.skeleton_reference = "synthetic.skeleton.json"}, text)
                  .ok());
  Put("keys_reference.json", text);
  // The hand-written documents of the reader tests are valid too.
  Put("hand_dense.json", Dense().dump(2));
  Put("hand_keys.json", Keys().dump(2));

  // Real capture, when present: the first Bandai clip.
  if (auto bandai = testing::BandaiDir()) {
    for (const auto& entry : fs::directory_iterator(*bandai)) {
      if (entry.path().extension() != ".bvh") continue;
      BvhReader reader;
      auto motion = reader.ReadFile(entry.path().string(), {});
      ASSERT_TRUE(motion.ok()) << motion.status().message();
      ASSERT_TRUE(WriteJsonClip(motion->skeleton, motion->clip, {}, text).ok());
      Put("bandai.json", text);
      break;
    }
  }

  json report;
  std::string why;
  if (!ValidateWithAjv(files_, &report, &why)) GTEST_SKIP() << why;
  for (const json& file : report["files"]) {
    EXPECT_TRUE(file["valid"].get<bool>()) << file.dump();
  }
  // And our reader takes back what it wrote (references resolved by a stand-in).
  const SkeletonResolver resolver = [&](const std::string&) -> Result<Skeleton> {
    return gait.skeleton;
  };
  for (const std::string& path : files_) {
    if (path.ends_with(".skeleton.json")) {
      EXPECT_TRUE(ReadJsonSkeletonFile(path).ok()) << path;
    } else {
      auto read = ReadJsonClipFile(path, resolver);
      EXPECT_TRUE(read.ok()) << path << ": " << read.status().message();
    }
  }
}

TEST_F(JsonSchemaTest, InvalidDocumentsAreRejectedByTheSchemaAndTheReader) {
  std::vector<std::pair<std::string, json>> cases;
  auto add = [&](const std::string& name, json doc) { cases.emplace_back(name, std::move(doc)); };
  json doc = Dense();
  doc["colour"] = "red";
  add("unknown_top_field", doc);
  doc = Keys();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["value"] = 1;
  add("unknown_key_field", doc);
  doc = Dense();
  doc["skeleton"]["joints"][0]["weight"] = 1;
  add("unknown_joint_field", doc);
  doc = Keys();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["t"] = "0.5";
  add("time_is_a_string", doc);
  doc = Dense();
  doc["fps"] = "30";
  add("fps_is_a_string", doc);
  doc = Dense();
  doc["tags"] = {{"gait", 1}};
  add("tag_is_a_number", doc);
  doc = Dense();
  doc.erase("name");
  add("no_name", doc);
  doc = Dense();
  doc["skeleton"]["joints"][1].erase("parent");
  add("joint_without_parent", doc);
  doc = Dense();
  doc["keys"] = Keys()["keys"];
  add("frames_and_keys", doc);
  doc = Dense();
  doc.erase("frames");
  add("neither_frames_nor_keys", doc);
  doc = Dense();
  doc["frames"]["rotations"][1][1] = {0.6, 0, 0.8};
  add("three_number_quaternion", doc);
  doc = Keys();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["rotation"] = {0, 0, 0, 1};
  add("rotation_and_euler", doc);
  doc = Keys();
  doc["keys"]["joints"]["LeftLeg"]["order"] = "XXY";
  add("bad_order", doc);
  doc = Dense();
  doc["fps"] = 0;
  add("zero_fps", doc);
  doc = Dense();
  doc["version"] = 2;
  add("version_2", doc);
  doc = Dense();
  doc["format"] = "motionkb-skeleton";
  add("skeleton_format_on_a_clip", doc);
  doc = Keys();
  doc["keys"]["duration"] = -1;
  add("negative_duration", doc);
  doc = Dense();
  doc["skeleton"]["joints"][2]["limits"].erase("max_deg");
  add("limits_without_max", doc);

  for (const auto& [name, bad] : cases) Put(name + ".json", bad.dump(2));
  for (size_t i = 0; i < cases.size(); ++i) {
    auto read = ParseJsonClip(cases[i].second.dump(2), cases[i].first + ".json");
    EXPECT_FALSE(read.ok()) << cases[i].first << ": our reader accepted it";
    if (!read.ok()) {
      EXPECT_EQ(read.status().message().rfind(cases[i].first + ".json", 0), 0u)
          << read.status().message();
    }
  }
  json report;
  std::string why;
  if (!ValidateWithAjv(files_, &report, &why)) GTEST_SKIP() << why;
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_FALSE(report["files"][i]["valid"].get<bool>())
        << cases[i].first << ": the schema accepted it";
    EXPECT_FALSE(report["files"][i]["errors"].empty()) << cases[i].first;
  }
}

TEST_F(JsonSchemaTest, RulesOnlyTheReaderChecks) {
  // Well-formed by the schema, wrong by the specification's other rules.
  std::vector<std::pair<std::string, json>> cases;
  json doc = Keys();
  doc["keys"]["joints"]["LeftLeg"]["keys"][1]["t"] = 0;
  cases.emplace_back("repeated_key_time", doc);
  doc = Keys();
  doc["keys"]["joints"]["Tail"] = {{"keys", json::array()}};
  cases.emplace_back("unknown_joint_track", doc);
  doc = Dense();
  doc["skeleton"]["joints"][2]["parent"] = "Hipz";
  cases.emplace_back("unknown_parent", doc);
  doc = Dense();
  doc["frames"]["rotations"].erase(1);
  cases.emplace_back("frame_counts_disagree", doc);
  doc = Dense();
  doc["skeleton"]["joints"][2]["limits"]["min_deg"][0] = 60;
  cases.emplace_back("min_above_max", doc);
  for (const auto& [name, text] : cases) Put(name + ".json", text.dump());
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_FALSE(ParseJsonClip(cases[i].second.dump(), cases[i].first).ok()) << cases[i].first;
  }
  json report;
  std::string why;
  if (!ValidateWithAjv(files_, &report, &why)) GTEST_SKIP() << why;
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(report["files"][i]["valid"].get<bool>())
        << cases[i].first << " " << report["files"][i].dump();
  }
}

TEST_F(JsonSchemaTest, TheSpecificationsExamplesAreValid) {
  // Every complete document (a ```json block with "format") in docs/json-clip.md.
  std::ifstream in(testing::SourceDir() / "docs" / "json-clip.md");
  ASSERT_TRUE(in) << "docs/json-clip.md";
  std::string line, block;
  bool inside = false;
  std::vector<json> documents;
  while (std::getline(in, line)) {
    if (!inside && line == "```json") {
      inside = true;
      block.clear();
    } else if (inside && line == "```") {
      inside = false;
      json doc = json::parse(block, nullptr, false);
      if (doc.is_object() && doc.contains("format")) documents.push_back(std::move(doc));
    } else if (inside) {
      block += line + "\n";
    }
  }
  ASSERT_EQ(documents.size(), 3u) << "the dense, keys and skeleton examples";
  Skeleton first;
  for (size_t i = 0; i < documents.size(); ++i) {
    const std::string name = "example" + std::to_string(i) + ".json";
    Put(name, documents[i].dump(2));
    if (documents[i]["format"] == "motionkb-skeleton") {
      auto skeleton = ParseJsonSkeleton(documents[i].dump(), name);
      EXPECT_TRUE(skeleton.ok()) << skeleton.status().message();
      continue;
    }
    auto clip = ParseJsonClip(documents[i].dump(), name,
                              [&](const std::string&) -> Result<Skeleton> { return first; });
    ASSERT_TRUE(clip.ok()) << clip.status().message();
    if (i == 0) first = clip->skeleton;
  }
  json report;
  std::string why;
  if (!ValidateWithAjv(files_, &report, &why)) GTEST_SKIP() << why;
  for (const json& file : report["files"]) EXPECT_TRUE(file["valid"].get<bool>()) << file.dump();
}

}  // namespace
}  // namespace motionkb
