// The locomotion commands of the real binary: synth, fit-steps and bench synth, on a small
// synthetic walk library.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "db/library.h"
#include "tests/support/synthetic_gait.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::Process;

class LocomotionCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("walks.mkb");
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok());
    testing::GaitSpec spec;
    auto skeleton = (*library)->PutSkeleton(testing::SyntheticHumanoid(spec));
    ASSERT_TRUE(skeleton.ok());
    int n = 0;
    for (double speed : {0.9, 1.3, 1.7}) {
      spec.speed = speed;
      spec.cadence = 80.0 + 30.0 * speed;
      testing::SyntheticGait gait = testing::MakeGait(spec);
      gait.clip.name = "walk-" + std::to_string(n++);
      gait.clip.group = "walk";
      gait.clip.tags["style"] = "plain";
      gait.clip.skeleton_id = *skeleton;
      ASSERT_TRUE((*library)->PutClip(gait.clip).ok());
    }
  }

  Process Motionkb(const std::vector<std::string>& args) {
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--library", library_});
    return testing::RunMotionkb(all, temp_);
  }

  testing::TempDir temp_;
  std::string library_;
};

TEST_F(LocomotionCliTest, SynthWritesAClipAndReportsSourcesAndMeasuredSpeed) {
  const std::string out = temp_.File("synth.bvh");
  Process run = Motionkb({"synth", "--type", "walk", "--tag", "style=plain", "--speed", "1.1",
                          "--duration", "3", "-o", out, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_GE(j["sources"].size(), 2u);
  double weights = 0.0;
  for (const auto& s : j["sources"]) weights += s["weight"].get<double>();
  EXPECT_NEAR(weights, 1.0, 1e-9);
  EXPECT_NEAR(j["measured"]["speed"].get<double>(), 1.1, 0.05 * 1.1);
  EXPECT_EQ(j["frames"].get<int>(), 91);
  // What a viewer sees, against the sources: as good as they are (facing forward, no snap).
  const auto& viewer = j["viewer"];
  EXPECT_FALSE(viewer["worse_than_sources"].get<bool>()) << viewer;
  EXPECT_TRUE(viewer["warnings"].empty()) << viewer;
  EXPECT_LT(viewer["facing_vs_travel_deg"]["median"].get<double>(), 10.0) << viewer;
  EXPECT_GT(viewer["facing_vs_travel_deg"]["frames"].get<int>(), 60) << viewer;
  EXPECT_LT(viewer["joint_step_deg"]["max"].get<double>(),
            viewer["joint_step_deg"]["sources_max"].get<double>() + 5.0)
      << viewer;
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_EQ(testing::ReadFile(out).rfind("HIERARCHY", 0), 0u);
  // Saved into the library, then fit to a distance from there; JSON output this time.
  Process saved =
      Motionkb({"synth", "--type", "walk", "--speed", "1.5", "--duration", "4", "--save-as",
                "walk-1.5", "--group", "synth", "-o", temp_.File("synth.json")});
  ASSERT_EQ(saved.exit_code, 0) << saved.err;
  const size_t measured = saved.out.find("measured ");
  ASSERT_NE(measured, std::string::npos) << saved.out;
  EXPECT_NEAR(std::stod(saved.out.substr(measured + 9)), 1.5, 0.05 * 1.5) << saved.out;
  EXPECT_NE(saved.out.find("saved as clip #"), std::string::npos) << saved.out;
  EXPECT_NE(saved.out.find("facing vs travel "), std::string::npos) << saved.out;
  EXPECT_NE(saved.out.find("largest joint step against the sources: "), std::string::npos)
      << saved.out;
  EXPECT_EQ(saved.out.find("warning:"), std::string::npos) << saved.out;
  Process fit = Motionkb({"fit-steps", "walk-1.5", "--distance", "4.2", "--min-step", "0.5",
                          "--max-step", "0.9", "-o", temp_.File("fit.glb"), "--json"});
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const auto f = nlohmann::json::parse(fit.out);
  const int steps = f["steps"].get<int>();
  EXPECT_GE(f["step_length"].get<double>(), 0.5);
  EXPECT_LE(f["step_length"].get<double>(), 0.9);
  EXPECT_NEAR(f["step_length"].get<double>() * steps, 4.2, 1e-9);
  EXPECT_LT(f["end_error_cm"].get<double>(), 2.0);
  EXPECT_EQ(f["steps_counted"].get<int>(), steps);
  EXPECT_TRUE(std::filesystem::exists(temp_.File("fit.glb")));
}

// --type takes a group path as the service's types do: normalised ("/walk/" is walk), and a
// path that is none is refused naming the flag.
TEST_F(LocomotionCliTest, SynthTypesAreGroupPathsAsOverHttp) {
  Process slashed = Motionkb({"synth", "--type", "/walk/", "--speed", "1.1", "--duration", "1",
                              "-o", temp_.File("slashed.json"), "--json"});
  ASSERT_EQ(slashed.exit_code, 0) << slashed.err;
  const auto j = nlohmann::json::parse(slashed.out);
  ASSERT_FALSE(j["sources"].empty()) << j;
  for (const auto& s : j["sources"]) {
    EXPECT_EQ(s["clip"].get<std::string>().rfind("walk-", 0), 0u) << s;
  }
  Process bad =
      Motionkb({"synth", "--type", "walk/../run", "--speed", "1.1", "-o", temp_.File("bad.json")});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--type: group path 'walk/../run' has a '..' segment"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(std::filesystem::exists(temp_.File("bad.json")));
}

TEST_F(LocomotionCliTest, ErrorsNameTheRangeAndTheMissingOutput) {
  Process fast = Motionkb({"synth", "--type", "walk", "--speed", "3.0", "-o", temp_.File("x.bvh")});
  EXPECT_EQ(fast.exit_code, 1);
  EXPECT_NE(fast.err.find("walk covers 0.9"), std::string::npos) << fast.err;
  EXPECT_NE(fast.err.find("3.00 m/s asked"), std::string::npos) << fast.err;
  Process nowhere = Motionkb({"synth", "--type", "walk", "--speed", "1.2"});
  EXPECT_NE(nowhere.exit_code, 0);
  EXPECT_NE(nowhere.err.find("-o FILE"), std::string::npos) << nowhere.err;
  Process bad_clip =
      Motionkb({"fit-steps", "no-such-clip", "--distance", "3", "-o", temp_.File("y.bvh")});
  EXPECT_EQ(bad_clip.exit_code, 1);
  EXPECT_NE(bad_clip.err.find("no-such-clip"), std::string::npos) << bad_clip.err;
  Process impossible = Motionkb({"fit-steps", "walk-0", "--distance", "1.0", "--min-step", "0.8",
                                 "--max-step", "0.9", "-o", temp_.File("z.bvh")});
  EXPECT_EQ(impossible.exit_code, 1);
  EXPECT_NE(impossible.err.find("cannot be covered in whole steps"), std::string::npos)
      << impossible.err;
  // Two steps over 3 m would be 1.5 m steps: refused, naming the range, not stretched.
  Process stretched =
      Motionkb({"fit-steps", "walk-1", "--distance", "3", "--steps", "2", "--min-step", "0.5",
                "--max-step", "0.9", "-o", temp_.File("s.bvh")});
  EXPECT_EQ(stretched.exit_code, 1);
  EXPECT_NE(stretched.err.find("3.00 m in 2 steps is 1.500 m a step, outside the step range "
                               "0.500..0.900 m (4..6 steps fit)"),
            std::string::npos)
      << stretched.err;
  EXPECT_FALSE(std::filesystem::exists(temp_.File("s.bvh")));
  Process cadence = Motionkb(
      {"fit-steps", "walk-1", "--distance", "3", "--min-cadence", "90", "-o", temp_.File("c.bvh")});
  EXPECT_EQ(cadence.exit_code, 1);
  EXPECT_NE(cadence.err.find("--min-cadence applies with --time"), std::string::npos)
      << cadence.err;
}

// A distance and a time: the printout tells what the result really does.
TEST_F(LocomotionCliTest, FitStepsWithATimeReportsTheRealStrideAndCadence) {
  Process run = Motionkb(
      {"fit-steps", "walk-1", "--distance", "6", "--time", "5", "-o", temp_.File("t.bvh")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("in a straight line"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("arriving at 5.000 s"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("cadence range"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("the analysis of the result: "), std::string::npos) << run.out;
  Process json_run = Motionkb({"fit-steps", "walk-1", "--distance", "6", "--time", "5", "-o",
                               temp_.File("t.json"), "--json"});
  ASSERT_EQ(json_run.exit_code, 0) << json_run.err;
  const auto j = nlohmann::json::parse(json_run.out);
  const int steps = j["steps"].get<int>();
  EXPECT_NEAR(j["arrival_time"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j["cadence"].get<double>(), 60.0 * steps / 5.0, 0.5);
  EXPECT_GE(j["cadence"].get<double>(), j["cadence_range"][0].get<double>());
  EXPECT_LE(j["cadence"].get<double>(), j["cadence_range"][1].get<double>());
  EXPECT_GE(j["step"].get<double>(), j["step_range"][0].get<double>() * 0.99);
  EXPECT_LE(j["step"].get<double>(), j["step_range"][1].get<double>() * 1.01);
  EXPECT_EQ(j["steps_counted"].get<int>(), steps);
  EXPECT_NEAR(j["measured"]["stride"].get<double>(), j["stride"].get<double>(),
              0.03 * j["stride"].get<double>());
}

// From standing to standing: the flags reach the job (query/start_stop.h) and the report says
// what it did; too few steps are refused naming the count.
TEST_F(LocomotionCliTest, FitStepsFromStandingToStanding) {
  Process json_run = Motionkb({"fit-steps", "walk-1", "--distance", "4", "--from-standing",
                               "--to-standing", "-o", temp_.File("st.bvh"), "--json"});
  ASSERT_EQ(json_run.exit_code, 0) << json_run.err;
  const auto j = nlohmann::json::parse(json_run.out);
  EXPECT_TRUE(j["from_standing"].get<bool>());
  EXPECT_TRUE(j["to_standing"].get<bool>());
  ASSERT_TRUE(j["start_stop"].is_object()) << json_run.out;
  EXPECT_LT(j["start_stop"]["start_speed"].get<double>(), 0.1);
  EXPECT_LT(j["start_stop"]["end_speed"].get<double>(), 0.1);
  EXPECT_GT(j["start_stop"]["start_s"].get<double>(), 0.0);
  EXPECT_LT(j["end_error_cm"].get<double>(), 10.0);
  EXPECT_EQ(j["steps_counted"].get<int>(), j["steps"].get<int>());
  Process text = Motionkb(
      {"fit-steps", "walk-1", "--distance", "4", "--to-standing", "-o", temp_.File("st2.bvh")});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("from standing: no, to standing: yes"), std::string::npos) << text.out;
  Process one = Motionkb({"fit-steps", "walk-1", "--distance", "0.7", "--steps", "1", "--min-step",
                          "0.3", "--max-step", "0.9", "--from-standing", "--to-standing", "-o",
                          temp_.File("st3.bvh")});
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_NE(one.err.find("1 step is too few to start from standing"), std::string::npos) << one.err;
  EXPECT_FALSE(std::filesystem::exists(temp_.File("st3.bvh")));
}

TEST_F(LocomotionCliTest, BenchSynthPrintsSweepErrorsAndTimings) {
  Process run = Motionkb({"bench", "synth", "--type", "walk", "--targets", "4", "--repeat", "3"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["sweeps"]["speed"]["targets"].size(), 4u);
  EXPECT_LE(j["sweeps"]["speed"]["speed_error_pct"]["max"].get<double>(), 5.0);
  EXPECT_GT(j["timing"]["blend_us"].get<double>(), 0.0);
  EXPECT_GT(j["timing"]["baseline_sample_and_blend_us"].get<double>(), 0.0);
}

}  // namespace
}  // namespace motionkb
