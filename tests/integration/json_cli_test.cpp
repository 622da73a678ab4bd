// The command line for JSON clips and joint limits, run as the real binary: `import FILE.json`
// (dense and keyframe, inline and referenced skeletons, --group overrides, errors that store
// nothing), `export CLIP -o FILE.json` round trips, `import --limits report|clamp|reject` on
// every format, and `limits SKELETON [--set|--clear|--from] [--json]`.

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "api/cli/cli_support.h"
#include "app/clip_output.h"
#include "base/content_hash.h"
#include "db/library.h"
#include "importers/json_clip.h"
#include "motion/joint_limits.h"
#include "motion/keyframe_clip.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using testing::Process;

// Hips (position + ZXY), Spine and LeftLeg (ZXY); LeftLeg turns about X by `step` degrees per
// frame, so frame f's only non-zero angle is f * step about X.
std::string LegBvh(int frames, double step) {
  return testing::ThreeJointBvh(frames, [step](int f) {
    return std::to_string(f * 2.0) + " 90 0 0 0 0 0 0 0 0 " + std::to_string(f * step) + " 0";
  });
}

// The angle about X of a rotation about X alone, degrees.
double XDegrees(const glm::quat& q) {
  return 2.0 * std::atan2(q.x, q.w) * 180.0 / std::numbers::pi;
}

class JsonCliTest : public ::testing::Test {
 protected:
  void SetUp() override { library_ = temp_.File("lib.mkb"); }

  Process Motionkb(const std::vector<std::string>& args, const std::string& library = "") {
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--library", library.empty() ? library_ : library});
    return testing::RunMotionkb(all, temp_);
  }

  std::unique_ptr<Library> Open(const std::string& library = "") {
    auto opened = Library::Open(library.empty() ? library_ : library, {.read_only = true});
    EXPECT_TRUE(opened.ok()) << opened.status().message();
    return opened.ok() ? std::move(opened).value() : nullptr;
  }

  Clip Stored(const std::string& name, const std::string& library = "") {
    auto lib = Open(library);
    auto info = lib->FindClip(name);
    EXPECT_TRUE(info.ok()) << info.status().message();
    auto clip = lib->ReadClip(info->id);
    EXPECT_TRUE(clip.ok()) << clip.status().message();
    return clip.ok() ? std::move(clip).value() : Clip{};
  }

  int64_t ClipCount(const std::string& library = "") {
    auto lib = Open(library);
    auto counts = lib->Counts();
    return counts.ok() ? counts->clips : -1;
  }

  // Imports a short in-range clip so that the skeleton is stored, then limits LeftLeg's x.
  void StoreSkeletonWithLegLimit() {
    const std::string base = temp_.Write("base.bvh", LegBvh(3, 10.0));
    ASSERT_EQ(Motionkb({"import", base}).exit_code, 0);
    const Process set = Motionkb({"limits", "base", "--set", "LeftLeg:x=-5..50", "--order", "ZXY"});
    ASSERT_EQ(set.exit_code, 0) << set.err;
  }

  testing::TempDir temp_;
  std::string library_;
};

TEST_F(JsonCliTest, ExportImportRoundTripIsBitExact) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(30, 3.7));
  ASSERT_EQ(Motionkb({"import", bvh, "--group", "studio", "--tag", "actor=kim"}).exit_code, 0);
  const std::string out = temp_.File("walk.json");
  const Process exported = Motionkb({"export", "walk", "-o", out});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.err.find("wrote " + out), std::string::npos) << exported.err;
  const json doc = json::parse(testing::ReadFile(out));
  EXPECT_EQ(doc["format"], "motionkb-clip");
  EXPECT_EQ(doc["group"], "studio");
  EXPECT_EQ(doc["tags"]["actor"], "kim");
  EXPECT_TRUE(doc["skeleton"].is_object());  // inline by default
  EXPECT_TRUE(doc.contains("frames"));

  const std::string other = temp_.File("other.mkb");
  const Process imported = Motionkb({"import", out}, other);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const Clip a = Stored("walk");
  const Clip b = Stored("walk", other);
  EXPECT_EQ(b.group, "studio");
  EXPECT_EQ(b.tags, a.tags);
  EXPECT_EQ(b.fps, a.fps);
  EXPECT_EQ(b.source_file, "walk.json");
  testing::ExpectSameBits(b.root_positions, a.root_positions, "root positions");
  testing::ExpectSameBits(b.rotations, a.rotations, "rotations");
  auto lib = Open(other);
  auto skeleton = lib->GetSkeleton(b.skeleton_id);
  ASSERT_TRUE(skeleton.ok());
  EXPECT_EQ(skeleton->unit_scale, 0.01f);  // the BVH was in centimetres; JSON keeps the fact

  // Exported again from the second library: the same document; --format json to stdout too.
  const std::string again = temp_.File("again.json");
  ASSERT_EQ(Motionkb({"export", "walk", "-o", again}, other).exit_code, 0);
  EXPECT_EQ(testing::ReadFile(again), testing::ReadFile(out));
  const Process piped = Motionkb({"export", "walk", "--format", "json", "-o", "-"});
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.out, testing::ReadFile(out));
  // Importing the same document again changes nothing.
  const Process unchanged = Motionkb({"import", out}, other);
  ASSERT_EQ(unchanged.exit_code, 0);
  EXPECT_NE(unchanged.err.find("unchanged"), std::string::npos) << unchanged.err;
}

TEST_F(JsonCliTest, KeyframeDocumentsAreStoredAsKeysAndExportedAsKeys) {
  const json doc = {{"format", "motionkb-clip"},
                    {"version", 1},
                    {"name", "wave"},
                    {"group", "authored/gestures"},
                    {"description", "a slow wave"},
                    {"tags", {{"style", "calm"}}},
                    {"fps", 30},
                    {"skeleton",
                     {{"joints",
                       {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.9, 0}}},
                        {{"name", "Arm"}, {"parent", "Hips"}, {"offset", {0.2, 0.5, 0}}}}}}},
                    {"keys",
                     {{"duration", 1.0},
                      {"joints",
                       {{"Arm",
                         {{"order", "XYZ"},
                          {"keys",
                           {{{"t", 0}, {"euler_deg", {0, 0, 0}}},
                            {{"t", 0.5}, {"euler_deg", {40, 0, 0}}},
                            {{"t", 1}, {"euler_deg", {0, 0, 0}}}}}}}}}}}};
  const std::string path = temp_.Write("wave.json", doc.dump(2));
  const Process imported = Motionkb({"import", path, "--tag", "take=2"});
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.err.find("authored/gestures/wave (31 frames)"), std::string::npos)
      << imported.err;
  const Clip clip = Stored("wave");
  EXPECT_EQ(clip.frame_count(), 31);  // round(1.0 * 30) + 1
  EXPECT_EQ(clip.description, "a slow wave");
  EXPECT_EQ(clip.tags.at("style"), "calm");
  EXPECT_EQ(clip.tags.at("take"), "2");
  // The keys are interpolated: the key at 0.5 s (frame 15) is met, 40 degrees about X.
  EXPECT_NEAR(XDegrees(clip.rotations[15 * 2 + 1]), 40.0, 1e-3);
  EXPECT_NEAR(XDegrees(clip.rotations[0 * 2 + 1]), 0.0, 1e-3);

  const std::string out = temp_.File("wave_out.json");
  const Process exported = Motionkb({"export", "wave", "-o", out});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const json back = json::parse(testing::ReadFile(out));
  ASSERT_TRUE(back.contains("keys")) << "exported as dense frames: the keys were not stored";
  EXPECT_FALSE(back.contains("frames"));
  EXPECT_EQ(back["keys"]["joints"]["Arm"]["keys"].size(), 3u);
  EXPECT_EQ(back["tags"]["take"], "2");
  // Its frames, imported elsewhere, are the same bits.
  const std::string other = temp_.File("other.mkb");
  // (wave_out.json would name it 'wave_out': a one-clip file is named after the file.)
  ASSERT_EQ(Motionkb({"import", out, "--name", "wave"}, other).exit_code, 0);
  const Clip again = Stored("wave", other);
  testing::ExpectSameBits(again.rotations, clip.rotations, "baked rotations");
  testing::ExpectSameBits(again.root_positions, clip.root_positions, "baked root positions");

  // The authored document is the clip's source: importing it again unchanged is skipped, and
  // the keys stay (a later export is still the keyframe form).
  EXPECT_EQ(clip.source_file, "wave.json");
  EXPECT_EQ(clip.content_hash.rfind("xxh3-128:", 0), 0u) << clip.content_hash;
  const Process repeated = Motionkb({"import", path, "--tag", "take=2"});
  ASSERT_EQ(repeated.exit_code, 0) << repeated.err;
  EXPECT_NE(repeated.err.find("unchanged"), std::string::npos) << repeated.err;
  ASSERT_EQ(Motionkb({"export", "wave", "-o", out}).exit_code, 0);
  EXPECT_TRUE(json::parse(testing::ReadFile(out)).contains("keys"));
}

TEST_F(JsonCliTest, GroupFlagOverridesTheDocumentsGroup) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(5, 1.0));
  ASSERT_EQ(Motionkb({"import", bvh, "--group", "from/bvh"}).exit_code, 0);
  const std::string out = temp_.File("walk.json");
  ASSERT_EQ(Motionkb({"export", "walk", "-o", out}).exit_code, 0);
  const std::string other = temp_.File("other.mkb");
  const Process imported = Motionkb({"import", out, "--group", "elsewhere"}, other);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_EQ(Stored("walk", other).group, "elsewhere");
}

TEST_F(JsonCliTest, SkeletonReferencesResolveByIdFileAndName) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(5, 1.0));
  ASSERT_EQ(Motionkb({"import", bvh}).exit_code, 0);
  const std::string dense = temp_.File("walk.json");
  ASSERT_EQ(Motionkb({"export", "walk", "-o", dense}).exit_code, 0);
  json doc = json::parse(testing::ReadFile(dense));
  const json skeleton = doc["skeleton"];

  // "#1": the stored record.
  doc["name"] = "by_id";
  doc["skeleton"] = "#1";
  ASSERT_EQ(Motionkb({"import", temp_.Write("by_id.json", doc.dump())}).exit_code, 0);
  // A stored skeleton's name (a BVH rig is named after its root joint).
  doc["name"] = "by_name";
  doc["skeleton"] = "Hips";
  const Process by_name = Motionkb({"import", temp_.Write("by_name.json", doc.dump())});
  ASSERT_EQ(by_name.exit_code, 0) << by_name.err;
  // A skeleton document beside the clip, into a library that has no skeleton yet.
  json skeleton_doc = skeleton;
  skeleton_doc["format"] = "motionkb-skeleton";
  skeleton_doc["version"] = 1;
  fs::create_directories(temp_.path() / "clips");
  temp_.Write("clips/humanoid.skeleton.json", skeleton_doc.dump(2));
  doc["name"] = "by_file";
  doc["skeleton"] = "humanoid.skeleton.json";
  const std::string by_file = temp_.Write("clips/by_file.json", doc.dump());
  const std::string fresh = temp_.File("fresh.mkb");
  // The skeleton document named beside the clip (a glob would) is skipped, not failed.
  const Process from_file =
      Motionkb({"import", temp_.File("clips/humanoid.skeleton.json"), by_file}, fresh);
  ASSERT_EQ(from_file.exit_code, 0) << from_file.out << from_file.err;
  EXPECT_NE(from_file.err.find("skipped " + temp_.File("clips/humanoid.skeleton.json")),
            std::string::npos)
      << from_file.err;

  const Clip walk = Stored("walk");
  for (const char* name : {"by_id", "by_name"}) {
    const Clip clip = Stored(name);
    EXPECT_EQ(clip.skeleton_id, walk.skeleton_id) << name;
    testing::ExpectSameBits(clip.rotations, walk.rotations, name);
  }
  testing::ExpectSameBits(Stored("by_file", fresh).rotations, walk.rotations, "by_file");

  // A reference that names nothing fails, naming it; nothing is stored.
  doc["name"] = "dangling";
  doc["skeleton"] = "#99";
  const Process dangling = Motionkb({"import", temp_.Write("dangling.json", doc.dump())});
  EXPECT_EQ(dangling.exit_code, 1);
  EXPECT_NE(dangling.out.find("dangling.json: skeleton: no stored skeleton #99"), std::string::npos)
      << dangling.out;
  doc["skeleton"] = "nobody";
  const Process nobody = Motionkb({"import", temp_.Write("nobody.json", doc.dump())});
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_NE(nobody.out.find("no stored skeleton named 'nobody'"), std::string::npos) << nobody.out;
  EXPECT_EQ(ClipCount(), 3);
}

TEST_F(JsonCliTest, BadDocumentsFailNamingFileAndFieldAndStoreNothing) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(5, 1.0));
  ASSERT_EQ(Motionkb({"import", bvh}).exit_code, 0);
  const std::string out = temp_.File("walk.json");
  ASSERT_EQ(Motionkb({"export", "walk", "-o", out}).exit_code, 0);
  json doc = json::parse(testing::ReadFile(out));
  doc["name"] = "broken";
  doc["frames"]["rotations"][3][2] = {0, 0, 1};
  const std::string broken = temp_.Write("broken.json", doc.dump(2));
  const std::string syntax =
      temp_.Write("syntax.json", "{\n  \"format\": \"motionkb-clip\"\n  \"version\": 1\n}\n");
  const std::string other = temp_.File("other.mkb");
  const Process failed = Motionkb({"import", broken, syntax}, other);
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.out.find(broken +
                            ": frames.rotations[3][2]: expected a quaternion [x, y, z, w], found "
                            "3 numbers"),
            std::string::npos)
      << failed.out;
  // The missing comma is found at the next token, "version" (columns 3..11), and reported at
  // its last byte, the byte the parser had read.
  EXPECT_NE(failed.out.find(syntax + ":3:11: JSON syntax error"), std::string::npos) << failed.out;
  EXPECT_EQ(ClipCount(other), 0);
}

TEST_F(JsonCliTest, LimitsRejectStoresNothingAndNamesTheJointFrameAndAngle) {
  StoreSkeletonWithLegLimit();
  // LeftLeg reaches 54 degrees at frame 6 (9 per frame), beyond the 50 allowed.
  const std::string over = temp_.Write("over.bvh", LegBvh(10, 9.0));
  const Process rejected = Motionkb({"import", over, "--limits", "reject"});
  EXPECT_EQ(rejected.exit_code, 1);
  EXPECT_NE(rejected.out.find("over.bvh"), std::string::npos) << rejected.out;
  EXPECT_NE(rejected.out.find("'LeftLeg'"), std::string::npos) << rejected.out;
  EXPECT_NE(rejected.out.find("frame 6"), std::string::npos) << rejected.out;
  EXPECT_NE(rejected.out.find("54"), std::string::npos) << rejected.out;
  EXPECT_EQ(ClipCount(), 1);  // only base
  auto lib = Open();
  EXPECT_FALSE(lib->FindClip("over").ok());
}

TEST_F(JsonCliTest, LimitsReportStoresAsIsAndClampStoresClampedAngles) {
  StoreSkeletonWithLegLimit();
  const std::string over = temp_.Write("over.bvh", LegBvh(10, 9.0));  // 54..81 deg at 6..9
  const Process reported = Motionkb({"import", over});                // report is the default
  ASSERT_EQ(reported.exit_code, 0) << reported.err;
  EXPECT_NE(reported.err.find("warning: " + over + ": 4 joint angles outside their joint limits"),
            std::string::npos)
      << reported.err;
  EXPECT_NE(reported.err.find("first: clip 'over': joint 'LeftLeg' frame 6"), std::string::npos)
      << reported.err;
  const Clip as_is = Stored("over");
  EXPECT_NEAR(XDegrees(as_is.rotations[9 * 3 + 2]), 81.0, 1e-3);

  const Process clamped = Motionkb({"import", over, "--limits", "clamp", "--replace", "--json"});
  ASSERT_EQ(clamped.exit_code, 0) << clamped.err;
  const json report = json::parse(clamped.out);
  EXPECT_EQ(report["results"][0]["limit_violations"], 4);
  EXPECT_EQ(report["results"][0]["clamped"], true);
  const Clip clip = Stored("over");
  for (int f = 0; f < 10; ++f) {
    const double expected = std::min(9.0 * f, 50.0);
    EXPECT_NEAR(XDegrees(clip.rotations[static_cast<size_t>(f) * 3 + 2]), expected, 1e-2)
        << "frame " << f;
  }
  // In-range frames and other joints are untouched.
  for (int f = 0; f <= 5; ++f) {
    const size_t i = static_cast<size_t>(f) * 3 + 2;
    EXPECT_EQ(std::memcmp(&clip.rotations[i], &as_is.rotations[i], sizeof(glm::quat)), 0) << f;
  }
  testing::ExpectSameBits(clip.root_positions, as_is.root_positions, "root positions");

  // Text output says what was clamped.
  const Process text = Motionkb({"import", over, "--limits", "clamp", "--replace"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.err.find("clamped: " + over + ": 4 joint angles clamped into their joint limits"),
            std::string::npos)
      << text.err;
}

TEST_F(JsonCliTest, LimitsApplyToJsonDocumentsWithInlineLimits) {
  const std::string bvh = temp_.Write("leg.bvh", LegBvh(10, 10.0));
  ASSERT_EQ(Motionkb({"import", bvh}).exit_code, 0);
  const std::string out = temp_.File("leg.json");
  ASSERT_EQ(Motionkb({"export", "leg", "-o", out}).exit_code, 0);
  json doc = json::parse(testing::ReadFile(out));
  doc["skeleton"]["joints"][2]["limits"] = {
      {"order", "ZXY"}, {"min_deg", {-180, -5, -180}}, {"max_deg", {180, 50, 180}}};
  const std::string limited = temp_.Write("limited.json", doc.dump());
  const std::string other = temp_.File("other.mkb");
  const Process rejected = Motionkb({"import", limited, "--limits", "reject"}, other);
  EXPECT_EQ(rejected.exit_code, 1);
  EXPECT_NE(rejected.out.find("frame 6"), std::string::npos) << rejected.out;
  EXPECT_EQ(ClipCount(other), 0);
}

TEST_F(JsonCliTest, LimitsCommandShowsSetsAndClears) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(3, 1.0));
  ASSERT_EQ(Motionkb({"import", bvh}).exit_code, 0);
  // A joint without limits starts unlimited on the other axes, in --order.
  Process set = Motionkb({"limits", "#1", "--set", "LeftLeg:x=-120..30", "--set",
                          "LeftLeg:z=-45..30", "--order", "XYZ"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(set.out.find("LeftLeg  XYZ    x -120..30  y -180..180  z -45..30"), std::string::npos)
      << set.out;
  // Setting one axis keeps the others; the clip name finds its skeleton.
  set = Motionkb({"limits", "walk", "--set", "LeftLeg:y=-40..40", "--set", "Spine:y=-10..10"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  const Process shown = Motionkb({"limits", "1", "--json"});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  const json limits = json::parse(shown.out);
  EXPECT_EQ(limits["skeleton"]["id"], 1);
  const json& leg = limits["joints"][2];
  EXPECT_EQ(leg["name"], "LeftLeg");
  EXPECT_EQ(leg["limits"]["order"], "XYZ");
  const double expected_min[] = {-120, -40, -45};
  const double expected_max[] = {30, 40, 30};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(leg["limits"]["min_deg"][i].get<double>(), expected_min[i], 1e-4) << i;
    EXPECT_NEAR(leg["limits"]["max_deg"][i].get<double>(), expected_max[i], 1e-4) << i;
  }
  // Spine got ZXY (the default order): y is its third listed axis.
  EXPECT_EQ(limits["joints"][1]["limits"]["order"], "ZXY");
  EXPECT_NEAR(limits["joints"][1]["limits"]["min_deg"][2].get<double>(), -10.0, 1e-4);
  EXPECT_TRUE(limits["joints"][0]["limits"].is_null());

  // The stored skeleton agrees (radians inside).
  {
    auto lib = Open();
    auto skeleton = lib->GetSkeleton(1);
    ASSERT_TRUE(skeleton.ok());
    ASSERT_TRUE(skeleton->joints[2].limits.has_value());
    EXPECT_NEAR(skeleton->joints[2].limits->min.x, -120.0 * std::numbers::pi / 180.0, 1e-6);
  }

  const Process cleared = Motionkb({"limits", "1", "--clear", "Spine", "--json"});
  ASSERT_EQ(cleared.exit_code, 0) << cleared.err;
  EXPECT_TRUE(json::parse(cleared.out)["joints"][1]["limits"].is_null());

  // Errors name the joint or the malformed flag, and change nothing.
  Process bad = Motionkb({"limits", "1", "--set", "LeftLge:x=1..2"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("no joint 'LeftLge'"), std::string::npos) << bad.err;
  bad = Motionkb({"limits", "1", "--set", "LeftLeg:x=30"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--set 'LeftLeg:x=30': no MIN..MAX range"), std::string::npos) << bad.err;
  bad = Motionkb({"limits", "1", "--set", "LeftLeg:q=1..2"});
  EXPECT_NE(bad.err.find("axis 'q' is not x, y or z"), std::string::npos) << bad.err;
  bad = Motionkb({"limits", "1", "--set", "LeftLeg=1..2"});
  EXPECT_NE(bad.err.find("no JOINT:AXIS before '='"), std::string::npos) << bad.err;
  bad = Motionkb({"limits", "1", "--clear", "Tail"});
  EXPECT_NE(bad.err.find("--clear Tail: skeleton #1 has no joint 'Tail'"), std::string::npos)
      << bad.err;
  bad = Motionkb({"limits", "#7"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("skeleton #7 does not exist"), std::string::npos) << bad.err;
  const json after = json::parse(Motionkb({"limits", "1", "--json"}).out);
  EXPECT_EQ(after["joints"][2], leg);
}

TEST_F(JsonCliTest, LimitsFromASkeletonDocument) {
  const std::string bvh = temp_.Write("walk.bvh", LegBvh(3, 1.0));
  ASSERT_EQ(Motionkb({"import", bvh}).exit_code, 0);
  ASSERT_EQ(Motionkb({"limits", "1", "--set", "Spine:x=-10..10"}).exit_code, 0);
  const json document = {
      {"format", "motionkb-skeleton"},
      {"version", 1},
      {"joints",
       {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.9, 0}}},
        {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.2, 0}}},
        {{"name", "LeftLeg"},
         {"parent", "Hips"},
         {"offset", {0.1, -0.05, 0}},
         {"limits",
          {{"order", "ZXY"}, {"min_deg", {-10, -5, -20}}, {"max_deg", {10, 150, 20}}}}}}}};
  const std::string path = temp_.Write("walk.skeleton.json", document.dump(2));
  const Process from = Motionkb({"limits", "walk", "--from", path, "--json"});
  ASSERT_EQ(from.exit_code, 0) << from.err;
  const json limits = json::parse(from.out);
  // The document lists Spine without limits: it is free now.
  EXPECT_TRUE(limits["joints"][1]["limits"].is_null());
  EXPECT_NEAR(limits["joints"][2]["limits"]["max_deg"][1].get<double>(), 150.0, 1e-4);

  json wrong = document;
  wrong["joints"][2]["name"] = "RightLeg";
  const Process bad =
      Motionkb({"limits", "walk", "--from", temp_.Write("wrong.skeleton.json", wrong.dump())});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("joint 'RightLeg' is not in skeleton #1"), std::string::npos) << bad.err;
}

// ------------------------------------------------------------------ app/clip_output.h

class ClipOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(opened.ok()) << opened.status().message();
    library_ = std::move(opened).value();
    skeleton_.name = "pair";
    skeleton_.joints = {{"Hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt},
                        {"Leg", 0, {0.1f, -0.05f, 0.0f}, std::nullopt}};
    skeleton_.end_sites = {{1, {0.0f, -0.8f, 0.0f}}};
    auto id = library_->PutSkeleton(skeleton_);
    ASSERT_TRUE(id.ok()) << id.status().message();
    skeleton_.id = *id;
    clip_.name = "computed";
    clip_.joint_count = 2;
    clip_.fps = 25.0;
    for (int f = 0; f < 12; ++f) {
      clip_.root_positions.push_back({0.01f * f, 0.9f, 0.0f});
      clip_.rotations.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
      const float half = 0.05f * f;
      clip_.rotations.emplace_back(std::cos(half), std::sin(half), 0.0f, 0.0f);
    }
  }
  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
  Skeleton skeleton_;
  Clip clip_;
};

TEST_F(ClipOutputTest, OptionsParseAndBadDestinationsAreRefused) {
  CLI::App app;
  auto* command = app.add_subcommand("synth");
  ClipOutput output;
  AddClipOutputOptions(*command, output);
  app.parse("synth -o out.json --save-as x --group a/b --replace", false);
  EXPECT_EQ(output.path, "out.json");
  EXPECT_EQ(output.save_as, "x");
  EXPECT_EQ(output.group, "a/b");
  EXPECT_TRUE(output.replace);
  EXPECT_TRUE(ValidateClipOutput(output).ok());

  Status none = ValidateClipOutput({});
  EXPECT_EQ(none.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.message().find("-o FILE"), std::string::npos) << none.message();
  Status text = ValidateClipOutput({.path = "out.txt"});
  EXPECT_EQ(text.message(), "-o out.txt: unknown extension (use .bvh, .json, .glb, .gltf or .csv)");
  EXPECT_TRUE(ValidateClipOutput({.path = "OUT.BVH"}).ok());
  Status group = ValidateClipOutput({.path = "out.bvh", .group = "g"});
  EXPECT_NE(group.message().find("--group applies to the stored clip"), std::string::npos);
  EXPECT_FALSE(ValidateClipOutput({.save_as = "x", .group = "a//b"}).ok());
}

TEST_F(ClipOutputTest, WritesEachFormatAndSavesTheClip) {
  // JSON and saved: the file reads back as the same bits, the stored clip too.
  const std::string json_path = temp_.File("out.json");
  auto id = WriteClipOutput(*library_, skeleton_, clip_,
                            {.path = json_path, .save_as = "made", .group = "computed/steps"});
  ASSERT_TRUE(id.ok()) << id.status().message();
  EXPECT_GT(*id, 0);
  auto read = ReadJsonClipFile(json_path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  testing::ExpectSameBits(read->clip->rotations, clip_.rotations, "file rotations");
  auto stored = library_->ReadClip(*id);
  ASSERT_TRUE(stored.ok()) << stored.status().message();
  EXPECT_EQ(stored->name, "made");
  EXPECT_EQ(stored->group, "computed/steps");
  EXPECT_EQ(stored->skeleton_id, skeleton_.id);
  EXPECT_EQ(stored->source_file, "out.json");
  EXPECT_EQ(stored->content_hash, ContentHash(testing::ReadFile(json_path)));
  testing::ExpectSameBits(stored->rotations, clip_.rotations, "stored rotations");
  testing::ExpectSameBits(stored->root_positions, clip_.root_positions, "stored positions");

  // Every other format, file only.
  for (const char* name : {"out.bvh", "out.glb", "out.gltf", "out.csv"}) {
    const std::string path = temp_.File(name);
    auto written = WriteClipOutput(*library_, skeleton_, clip_, {.path = path});
    ASSERT_TRUE(written.ok()) << name << ": " << written.status().message();
    EXPECT_EQ(*written, 0);
    EXPECT_FALSE(testing::ReadFile(path).empty()) << name;
  }
  EXPECT_EQ(testing::ReadFile(temp_.File("out.bvh")).rfind("HIERARCHY", 0), 0u);
  EXPECT_EQ(testing::ReadFile(temp_.File("out.glb")).rfind("glTF", 0), 0u);
  EXPECT_EQ(testing::ReadFile(temp_.File("out.csv")).rfind("frame,time,joint", 0), 0u);

  // A taken name fails before any file is written; --replace replaces it.
  const std::string again = temp_.File("again.bvh");
  auto taken = WriteClipOutput(*library_, skeleton_, clip_, {.path = again, .save_as = "made"});
  ASSERT_FALSE(taken.ok());
  EXPECT_EQ(taken.status().code(), StatusCode::kAlreadyExists);
  EXPECT_FALSE(fs::exists(again));
  auto replaced = WriteClipOutput(*library_, skeleton_, clip_,
                                  {.path = again, .save_as = "made", .replace = true});
  ASSERT_TRUE(replaced.ok()) << replaced.status().message();
  EXPECT_TRUE(fs::exists(again));
  // Saved without a file: the hash names the frames.
  auto saved = WriteClipOutput(*library_, skeleton_, clip_, {.save_as = "only saved"});
  ASSERT_TRUE(saved.ok()) << saved.status().message();
  auto info = library_->GetClipInfo(*saved);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->source_file, "");
  EXPECT_EQ(info->content_hash.rfind("xxh3-128:", 0), 0u);
  // A clip that does not fit the skeleton writes nothing.
  Clip bad = clip_;
  bad.rotations.pop_back();
  const std::string bad_path = temp_.File("bad.json");
  EXPECT_FALSE(WriteClipOutput(*library_, skeleton_, bad, {.path = bad_path}).ok());
  EXPECT_FALSE(fs::exists(bad_path));
}

TEST_F(JsonCliTest, LimitsClampKeepsAKeyframeClipsKeysClampedAndItsFramesReBake) {
  // A kick whose knee (x within -5..150, the others within 30) is keyed to 165 degrees.
  const json doc = {
      {"format", "motionkb-clip"},
      {"version", 1},
      {"name", "kick"},
      {"fps", 30},
      {"skeleton",
       {{"name", "leg"},
        {"joints",
         {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.95, 0}}},
          {{"name", "Knee"},
           {"parent", "Hips"},
           {"offset", {0.1, -0.45, 0}},
           {"limits", {{"order", "ZXY"}, {"min_deg", {-30, -5, -30}}, {"max_deg", {30, 150, 30}}}}},
          {{"name", "Foot"}, {"parent", "Knee"}, {"offset", {0, -0.45, 0}}}}}}},
      {"keys",
       {{"duration", 1.0},
        {"joints",
         {{"Knee",
           {{"order", "ZXY"},
            {"keys",
             {{{"t", 0.0}, {"euler_deg", {0, 10, 0}}},
              {{"t", 0.3}, {"euler_deg", {0, 140, 0}}},
              {{"t", 0.5}, {"euler_deg", {0, 165, 0}}},
              {{"t", 0.7}, {"euler_deg", {0, 145, 0}}},
              {{"t", 1.0}, {"euler_deg", {0, 0, 0}}}}}}},
          {"Foot",
           {{"keys",
             {{{"t", 0.0}, {"euler_deg", {0, 0, 0}}},
              {{"t", 1.0}, {"euler_deg", {0, 60, 0}}}}}}}}}}}};
  const std::string file = temp_.Write("kick.json", doc.dump(2));
  const Process clamped = Motionkb({"import", file, "--limits", "clamp", "--json"});
  ASSERT_EQ(clamped.exit_code, 0) << clamped.err << clamped.out;
  const json report = json::parse(clamped.out);
  EXPECT_EQ(report["results"][0]["clamped"], true) << clamped.out;
  EXPECT_GT(report["results"][0]["limit_violations"].get<int>(), 0) << clamped.out;

  auto lib = Open();
  auto info = lib->FindClip("kick");
  ASSERT_TRUE(info.ok()) << info.status().message();
  auto skeleton = lib->GetSkeleton(info->skeleton_id);
  ASSERT_TRUE(skeleton.ok());
  auto keys = lib->GetKeyframeClip(info->id);
  ASSERT_TRUE(keys.ok()) << keys.status().message();  // the keys are kept
  EXPECT_TRUE(keys->clamp_to_limits);
  const int knee = skeleton->FindJoint("Knee");
  ASSERT_EQ(keys->rotation_keys[knee].size(), 5u);
  // The key at 165 degrees now sits on the limit; the others are as authored.
  const glm::quat on_limit =
      glm::angleAxis(150.0f * std::numbers::pi_v<float> / 180.0f, glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_NEAR(std::abs(glm::dot(keys->rotation_keys[knee][2].rotation, on_limit)), 1.0, 1e-6);
  EXPECT_NEAR(XDegrees(keys->rotation_keys[knee][1].rotation), 140.0, 1e-3);
  // Every stored frame is within the limits, and the kept keys re-bake to them bit for bit.
  auto frames = lib->ReadClip(info->id);
  ASSERT_TRUE(frames.ok());
  EXPECT_TRUE(CheckJointLimits(*skeleton, *frames).ok());
  auto rebaked = BakeKeyframeClip(*keys, *skeleton);
  ASSERT_TRUE(rebaked.ok()) << rebaked.status().message();
  testing::ExpectSameBits(frames->rotations, rebaked->rotations, "rotations");
  testing::ExpectSameBits(frames->root_positions, rebaked->root_positions, "root positions");
  const Process check = Motionkb({"check"});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;

  // Reject still stores nothing; report stores the keys as authored, unclamped.
  const std::string other = temp_.File("other.mkb");
  EXPECT_EQ(Motionkb({"import", file, "--limits", "reject"}, other).exit_code, 1);
  EXPECT_EQ(ClipCount(other), 0);
  ASSERT_EQ(Motionkb({"import", file}, other).exit_code, 0);
  auto as_authored = Open(other);
  auto reported = as_authored->GetKeyframeClip(as_authored->FindClip("kick")->id);
  ASSERT_TRUE(reported.ok());
  EXPECT_FALSE(reported->clamp_to_limits);
  EXPECT_NEAR(XDegrees(reported->rotation_keys[knee][2].rotation), 165.0, 1e-3);

  // Exported, the keys say that their bake clamps; imported anywhere (report by default) they
  // give the same frames.
  const std::string out = temp_.File("kick-out.json");
  const Process exported = Motionkb({"export", "kick", "-o", out});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const json written = json::parse(testing::ReadFile(out));
  EXPECT_EQ(written["keys"]["clamp_to_limits"], true);
  EXPECT_FALSE(json::parse(testing::ReadFile(file))["keys"].contains("clamp_to_limits"));
  const std::string third = temp_.File("third.mkb");
  const Process again = Motionkb({"import", out, "--name", "kick"}, third);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.err.find("outside their joint limits"), std::string::npos) << again.err;
  const Clip copy = Stored("kick", third);
  testing::ExpectSameBits(copy.rotations, frames->rotations, "re-imported rotations");
}

}  // namespace
}  // namespace motionkb
