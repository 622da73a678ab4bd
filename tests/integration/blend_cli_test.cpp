// `motionkb sample`, `transition` and `quality` through the real binary, against real library
// files: small hand-written BVH clips, and the Bandai walks and runs when present.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::TempDir;

using testing::Process;

// Hips moving 1 cm per frame along +X at 90 cm height, Spine turning 1 degree per frame about Z.
std::string LineBvh(int frames) {
  std::string text =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 90 0\n  CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 "
      "Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 60 0\n    }\n  }\n}\n"
      "MOTION\nFrames: " +
      std::to_string(frames) + "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    text += std::to_string(f) + " 90 0 0 0 0 " + std::to_string(f) + " 0 0\n";
  }
  return text;
}

class BlendCliTest : public ::testing::Test {
 protected:
  Process Motionkb(const std::vector<std::string>& args) {
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--library", library_});
    return testing::RunMotionkb(all, temp_);
  }

  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    std::filesystem::create_directory(temp_.path() / "in");
    temp_.Write("in/line_a.bvh", LineBvh(31));
    temp_.Write("in/line_b.bvh", LineBvh(21));
    Process import = Motionkb({"import", (temp_.path() / "in").string()});
    ASSERT_EQ(import.exit_code, 0) << import.err;
  }

  TempDir temp_;
  std::string library_;
};

TEST_F(BlendCliTest, SampleBetweenFramesPrintsTheInterpolatedPose) {
  Process run = Motionkb({"sample", "line_a", "--time", std::to_string(2.5 / 30.0), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json pose = json::parse(run.out);
  EXPECT_NEAR(pose["frame"].get<double>(), 2.5, 1e-4);
  EXPECT_EQ(pose["wrap"], "clamp");
  EXPECT_EQ(pose["euler_order"], "ZXY");
  EXPECT_NEAR(pose["root_position"][0].get<double>(), 0.025, 1e-4);
  EXPECT_NEAR(pose["root_position"][1].get<double>(), 0.90, 1e-4);
  ASSERT_EQ(pose["joints"].size(), 2u);
  const json& spine = pose["joints"][1];
  EXPECT_EQ(spine["name"], "Spine");
  // 2.5 degrees about Z: [x, y, z, w] = [0, 0, sin(1.25 deg), cos(1.25 deg)].
  const double half = 1.25 * M_PI / 180.0;
  EXPECT_NEAR(spine["rotation"][2].get<double>(), std::sin(half), 1e-5);
  EXPECT_NEAR(spine["rotation"][3].get<double>(), std::cos(half), 1e-5);
  EXPECT_NEAR(spine["euler_deg"][0].get<double>(), 2.5, 1e-3);  // Z, listed first in ZXY
  EXPECT_NEAR(spine["world_position"][0].get<double>(), 0.025, 1e-4);
  EXPECT_NEAR(spine["world_position"][1].get<double>(), 1.10, 1e-4);
  // Text output names the joints too.
  Process text = Motionkb({"sample", "line_a", "--time", "0.1"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("Spine"), std::string::npos);
}

TEST_F(BlendCliTest, SampleLoopsOrClampsPastTheEnd) {
  // 31 frames: one second per cycle, 30 cm per cycle.
  Process loop = Motionkb({"sample", "line_a", "--time", "1.5", "--loop", "--json"});
  ASSERT_EQ(loop.exit_code, 0) << loop.err;
  EXPECT_NEAR(json::parse(loop.out)["root_position"][0].get<double>(), 0.45, 1e-4);
  Process clamp = Motionkb({"sample", "line_a", "--time", "1.5", "--json"});
  ASSERT_EQ(clamp.exit_code, 0) << clamp.err;
  EXPECT_NEAR(json::parse(clamp.out)["root_position"][0].get<double>(), 0.30, 1e-4);
}

TEST_F(BlendCliTest, SampleErrorsNameTheFlag) {
  Process nan = Motionkb({"sample", "line_a", "--time", "nan"});
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.err.find("--time"), std::string::npos) << nan.err;
  Process order = Motionkb({"sample", "line_a", "--time", "0", "--euler-order", "ABC"});
  EXPECT_EQ(order.exit_code, 1);
  EXPECT_NE(order.err.find("--euler-order 'ABC'"), std::string::npos) << order.err;
  Process missing = Motionkb({"sample", "nope", "--time", "0"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope"), std::string::npos) << missing.err;
}

TEST_F(BlendCliTest, TransitionWritesAFileAndSavesAClip) {
  const std::string out = temp_.File("t.bvh");
  Process run =
      Motionkb({"transition", "line_a@20", "line_b@5", "--duration", "0.2", "--method",
                "inertialize", "-o", out, "--save-as", "joined", "--group", "made", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json report = json::parse(run.out);
  EXPECT_EQ(report["method"], "inertialize");
  EXPECT_EQ(report["switch_frame"], 20);
  EXPECT_EQ(report["frames"], 21 + (20 - 5));
  EXPECT_NEAR(report["half_life"].get<double>(), 0.05, 1e-9);
  EXPECT_TRUE(report["quality"]["continuity"]["finite"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_NE(testing::ReadFile(out).find("Frames: 36"), std::string::npos);
  Process show = Motionkb({"show", "joined", "--json"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(json::parse(show.out)["frames"], 36);
  // The joined clip continues A's line: at the switch the root is where A left it, and it
  // keeps moving about 1 cm per frame.
  Process at = Motionkb({"sample", "joined", "--time", std::to_string(22 / 30.0), "--json"});
  ASSERT_EQ(at.exit_code, 0) << at.err;
  EXPECT_NEAR(json::parse(at.out)["root_position"][0].get<double>(), 0.22, 0.01);
}

TEST_F(BlendCliTest, RetimeStretchesAClipAlongTheSamePath) {
  // line_a: 31 frames (1 s), 1 cm per frame along +X. Twice as long: 61 frames, the same 30 cm.
  const std::string out = temp_.File("slow.bvh");
  Process run = Motionkb({"retime", "line_a", "--duration", "2", "-o", out, "--save-as", "slow",
                          "--group", "made", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json report = json::parse(run.out);
  EXPECT_EQ(report["frames"], 61);
  EXPECT_NEAR(report["source_duration"].get<double>(), 1.0, 1e-6);
  EXPECT_NE(testing::ReadFile(out).find("Frames: 61"), std::string::npos);
  Process end = Motionkb({"sample", "slow", "--time", "2", "--json"});
  ASSERT_EQ(end.exit_code, 0) << end.err;
  EXPECT_NEAR(json::parse(end.out)["root_position"][0].get<double>(), 0.30, 1e-4);
  // Half way through the new timeline is half way along the path.
  Process middle = Motionkb({"sample", "slow", "--time", "1", "--json"});
  ASSERT_EQ(middle.exit_code, 0) << middle.err;
  EXPECT_NEAR(json::parse(middle.out)["root_position"][0].get<double>(), 0.15, 1e-3);

  Process bad = Motionkb({"retime", "line_a", "--duration", "-1", "-o", out});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--duration"), std::string::npos) << bad.err;
  Process nowhere = Motionkb({"retime", "line_a", "--duration", "2"});
  EXPECT_EQ(nowhere.exit_code, 1);
  Process missing = Motionkb({"retime", "nope", "--duration", "2", "-o", out});
  EXPECT_NE(missing.err.find("nope"), std::string::npos) << missing.err;
}

TEST_F(BlendCliTest, TransitionErrorsNameTheBadValue) {
  const std::string out = temp_.File("t.bvh");
  Process range = Motionkb({"transition", "line_a@40", "line_b@0", "-o", out});
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_NE(range.err.find("frame 40 is outside clip 'line_a' (31 frames"), std::string::npos)
      << range.err;
  Process no_at = Motionkb({"transition", "line_a", "line_b@0", "-o", out});
  EXPECT_EQ(no_at.exit_code, 1);
  EXPECT_NE(no_at.err.find("'line_a': give CLIP@FRAME"), std::string::npos) << no_at.err;
  Process frame = Motionkb({"transition", "line_a@x", "line_b@0", "-o", out});
  EXPECT_NE(frame.err.find("frame 'x'"), std::string::npos) << frame.err;
  Process method = Motionkb({"transition", "line_a@3", "line_b@0", "--method", "morph", "-o", out});
  EXPECT_EQ(method.exit_code, 1);
  EXPECT_NE(method.err.find("--method: method 'morph'"), std::string::npos) << method.err;
  Process duration = Motionkb({"transition", "line_a@3", "line_b@0", "--duration", "0", "-o", out});
  EXPECT_NE(duration.err.find("--duration"), std::string::npos) << duration.err;
  Process half = Motionkb({"transition", "line_a@3", "line_b@0", "--half-life", "0.1", "-o", out});
  EXPECT_NE(half.err.find("--half-life applies to --method inertialize"), std::string::npos)
      << half.err;
  Process nowhere = Motionkb({"transition", "line_a@3", "line_b@0"});
  EXPECT_EQ(nowhere.exit_code, 1);
  EXPECT_NE(nowhere.err.find("-o FILE"), std::string::npos) << nowhere.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(BlendCliTest, QualityWithoutFeetSaysWhy) {
  Process run = Motionkb({"quality", "line_a", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json report = json::parse(run.out);
  ASSERT_EQ(report["clips"].size(), 1u);
  EXPECT_TRUE(report["clips"][0]["skate"].is_null());
  EXPECT_FALSE(report["clips"][0]["note"].get<std::string>().empty());
  EXPECT_NEAR(report["clips"][0]["continuity"]["max_rotation_step_deg"].get<double>(), 1.0, 1e-3);
}

TEST_F(BlendCliTest, BandaiWalkToRunTransitionAndQuality) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  const std::string in = (temp_.path() / "bandai").string();
  std::filesystem::create_directory(in);
  for (const char* name : {"dataset-1_walk_normal_001.bvh", "dataset-1_run_happy_001.bvh"}) {
    std::filesystem::copy_file(dir / name, std::filesystem::path(in) / name);
  }
  Process import = Motionkb({"import", in});
  ASSERT_EQ(import.exit_code, 0) << import.err;
  const std::string out = temp_.File("walk_run.glb");
  Process run = Motionkb({"transition", "dataset-1_walk_normal_001@77",
                          "dataset-1_run_happy_001@33", "--duration", "0.4", "-o", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json report = json::parse(run.out);
  EXPECT_TRUE(report["phase_aligned"].get<bool>());
  EXPECT_GT(report["quality"]["skate"]["contacts"].get<int>(), 8);
  EXPECT_TRUE(std::filesystem::exists(out));
  Process quality =
      Motionkb({"quality", "dataset-1_walk_normal_001", "dataset-1_run_happy_001", "--json"});
  ASSERT_EQ(quality.exit_code, 0) << quality.err;
  const json clips = json::parse(quality.out)["clips"];
  ASSERT_EQ(clips.size(), 2u);
  const double worst = std::max(clips[0]["skate"]["mean_cm"].get<double>(),
                                clips[1]["skate"]["mean_cm"].get<double>());
  EXPECT_LE(report["quality"]["skate"]["mean_cm"].get<double>(), worst + 1.0);
  Process sample = Motionkb({"sample", "dataset-1_walk_normal_001", "--time", "1.01", "--json"});
  ASSERT_EQ(sample.exit_code, 0) << sample.err;
  EXPECT_EQ(json::parse(sample.out)["joints"].size(), 22u);
}

}  // namespace
}  // namespace motionkb
