// `motionkb plan` through the real binary (docs/scene.md) over the sample library of data/, as
// `./run demo` imports it: the examples of data/scenes/ planned into each output format and
// read back with our readers, and bad scenes refused with exit 1 naming the field, nothing
// written.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/bvh_reader.h"
#include "importers/gltf_reader.h"
#include "importers/json_clip.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Process;

class PlanCliTest : public ::testing::Test {
 protected:
  // One library for the suite: the sample clips of data/ (each document names its group).
  static void SetUpTestSuite() {
    temp_ = new testing::TempDir;
    library_ = temp_->File("samples.mkb");
    ASSERT_EQ(testing::RunMotionkb({"init", "--library", library_}, *temp_).exit_code, 0);
    std::vector<std::string> args{"import", "--library", library_};
    for (const auto& entry : fs::directory_iterator(testing::SourceDir() / "data")) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() == ".json" && !name.ends_with(".skeleton.json")) {
        args.push_back(entry.path().string());
      }
    }
    const Process import = testing::RunMotionkb(args, *temp_);
    ASSERT_EQ(import.exit_code, 0) << import.err;
  }
  static void TearDownTestSuite() {
    delete temp_;
    temp_ = nullptr;
  }

  static std::string Example(const std::string& name) {
    return (testing::SourceDir() / "data" / "scenes" / (name + ".json")).string();
  }

  Process Plan(std::vector<std::string> args) {
    args.insert(args.begin(), {"plan", "--library", library_});
    return testing::RunMotionkb(args, scratch_);
  }

  // A scene file of `doc` in the scratch folder.
  std::string Scene(const std::string& name, const json& doc) {
    return scratch_.Write(name, doc.dump(2));
  }

  static testing::TempDir* temp_;
  static std::string library_;
  testing::TempDir scratch_;
};

testing::TempDir* PlanCliTest::temp_ = nullptr;
std::string PlanCliTest::library_;

TEST_F(PlanCliTest, TwoCharactersIntoOneGlbWithTheReport) {
  const std::string out = scratch_.File("together.glb");
  const Process run = Plan({Example("arrive_together"), "-o", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json report = json::parse(run.out);
  ASSERT_EQ(report["characters"].size(), 2u);
  EXPECT_EQ(report["characters"][0]["name"], "A");
  EXPECT_EQ(report["characters"][1]["name"], "B");
  EXPECT_EQ(report["output"], json({out}));
  EXPECT_EQ(report["fps"], 30.0);
  ASSERT_EQ(report["pairs"].size(), 1u);
  ASSERT_EQ(report["sync"].size(), 1u);
  // Every second has a state a new scene could start from.
  EXPECT_GE(report["characters"][0]["states"].size(), 2u);
  auto characters = ReadGltfCharacters(out);
  ASSERT_TRUE(characters.ok()) << characters.status().message();
  ASSERT_EQ(characters->size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const json& character = report["characters"][c];
    EXPECT_EQ((*characters)[c].skeleton.name, character["name"]);
    ASSERT_EQ((*characters)[c].clips.size(), 1u);
    EXPECT_EQ((*characters)[c].clips[0].frame_count(), character["frames"].get<int>());
  }
}

TEST_F(PlanCliTest, BvhPerCharacterAndJsonFramesAgreeWithTheReport) {
  const std::string dir = scratch_.File("bvh");
  Process run = Plan({Example("start_after"), "--format", "bvh", "-o", dir});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("wrote " + (fs::path(dir) / "A.bvh").string()), std::string::npos)
      << run.out;
  const std::string json_out = scratch_.File("plan.json");
  run = Plan({Example("start_after"), "-o", json_out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json document = json::parse(testing::ReadFile(json_out));
  ASSERT_EQ(document["clips"].size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    const std::string name = document["report"]["characters"][c]["name"];
    const int frames = document["report"]["characters"][c]["frames"];
    auto clip = ParseJsonClip(document["clips"][c].dump(), name);
    ASSERT_TRUE(clip.ok()) << clip.status().message();
    EXPECT_EQ(clip->clip->name, name);
    EXPECT_EQ(clip->clip->frame_count(), frames);
    BvhReader reader;
    auto bvh = reader.ReadFile((fs::path(dir) / (name + ".bvh")).string());
    ASSERT_TRUE(bvh.ok()) << bvh.status().message();
    EXPECT_EQ(bvh->clip.frame_count(), frames);
    EXPECT_NEAR(bvh->clip.fps, 30.0, 1e-3);
  }
  // The same scene planned twice gives the same bytes.
  const std::string again = scratch_.File("again.json");
  ASSERT_EQ(Plan({Example("start_after"), "-o", again}).exit_code, 0);
  EXPECT_EQ(testing::ReadFile(again), testing::ReadFile(json_out));
}

TEST_F(PlanCliTest, BadScenesExitOneNamingTheFieldAndWriteNothing) {
  const json good = json::parse(testing::ReadFile(Example("l_path")));
  struct Case {
    const char* why;
    json doc;
    const char* message;
  };
  std::vector<Case> cases;
  auto add = [&](const char* why, auto change, const char* message) {
    json doc = good;
    change(doc);
    cases.push_back({why, std::move(doc), message});
  };
  add(
      "unknown field", [](json& d) { d["characters"][0]["path"][0]["arrive"] = 3; },
      "characters[0].path[0].arrive: unknown field");
  add(
      "missing coordinate", [](json& d) { d["characters"][0]["path"][1]["to"] = {3}; },
      "characters[0].path[1].to: expected [x, z]");
  add(
      "zero-length stretch",
      [](json& d) {
        d["characters"][0]["path"][1]["to"] = {0, 4};
      },
      "characters[0].path[1].to: the stretch from [0, 4] to [0, 4] has no length");
  add(
      "duplicate names", [](json& d) { d["characters"].push_back(d["characters"][0]); },
      "characters[1].name: 'walker' is already the name of characters[0]");
  add(
      "unknown motion type", [](json& d) { d["characters"][0]["path"][1]["motion"] = "swim"; },
      "characters[0].path[1].motion");
  add(
      "unreachable timing", [](json& d) { d["characters"][0]["path"][0]["arrive_at"] = 0.5; },
      "walker");
  for (const Case& c : cases) {
    const std::string scene = Scene("bad.json", c.doc);
    const std::string out = scratch_.File("bad.glb");
    const Process run = Plan({scene, "-o", out});
    EXPECT_EQ(run.exit_code, 1) << c.why << ": " << run.out;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.why << ": " << run.err;
    EXPECT_NE(run.err.find(scene), std::string::npos) << c.why << ": " << run.err;
    EXPECT_FALSE(fs::exists(out)) << c.why;
  }
  // NaN is not JSON: the line and column of the syntax error.
  const std::string nan = scratch_.Write("nan.json", "{\"characters\": [\n  {\"name\": NaN}]}");
  Process run = Plan({nan});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(nan + ":2:"), std::string::npos) << run.err;
  // A format without a destination is a wrong command line.
  run = Plan({Example("l_path"), "--format", "bvh"});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  run = Plan({Example("l_path"), "--format", "csv", "-o", scratch_.File("x.csv")});
  EXPECT_EQ(run.exit_code, 2) << run.err;
}

}  // namespace
}  // namespace motionkb
