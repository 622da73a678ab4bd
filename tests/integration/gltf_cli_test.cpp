// The command line for glTF, CSV and meshes: `motionkb import FILE.glb|.gltf|.csv`,
// `motionkb export CLIP --format glb|gltf|bvh|csv [--mesh ...]`, `export --group G`, and
// `bench gltf`, run as the real binary.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "exporters/mannequin.h"
#include "exporters/mesh_skinning.h"
#include "importers/gltf_reader.h"
#include "tests/support/gltf_test_fixtures.h"
#include "tests/support/test_support.h"
#include "tests/support/three_joint_bvh.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

using testing::Process;

// A two-clip walk in centimetres, as BVH.
std::string WalkBvh(int frames, double step) {
  return testing::ThreeJointBvh(frames, [step](int f) {
    return std::to_string(f * step) + " 90 0 " + std::to_string(f % 7) + " 2 0 " +
           std::to_string(f) + " 0 0 0 " + std::to_string(-f) + " 0";
  });
}

class GltfCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    walk_ = temp_.Write("studio_walk.bvh", WalkBvh(30, 1.0));
    run_ = temp_.Write("studio_run.bvh", WalkBvh(20, 3.0));
  }
  Process Motionkb(const std::vector<std::string>& args, const std::string& library = "") {
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--library", library.empty() ? library_ : library});
    return testing::RunMotionkb(all, temp_);
  }

  testing::TempDir temp_;
  std::string library_, walk_, run_;
};

TEST_F(GltfCliTest, ExportsEveryFormatAndImportsGltfBackIntoAnotherLibrary) {
  ASSERT_EQ(Motionkb({"import", walk_, run_, "--group", "studio", "--tag", "actor=kim"}).exit_code,
            0);
  const std::string glb = temp_.File("walk.glb");
  Process exported = Motionkb({"export", "studio_walk", "--format", "glb", "-o", glb});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.err.find("wrote " + glb + " (1 clip of 1 skeleton, 30 frames"),
            std::string::npos)
      << exported.err;
  EXPECT_EQ(testing::ReadFile(glb).substr(0, 4), "glTF");
  // The format also follows from the output's extension; --mesh none leaves the body out.
  const std::string gltf = temp_.File("walk.gltf");
  ASSERT_EQ(
      Motionkb({"export", "studio_walk", "--mesh", "none", "--interpolation", "step", "-o", gltf})
          .exit_code,
      0);
  const nlohmann::json document = nlohmann::json::parse(testing::ReadFile(gltf));
  EXPECT_FALSE(document.contains("meshes"));
  EXPECT_EQ(document["animations"][0]["samplers"][0]["interpolation"], "STEP");
  EXPECT_EQ(document["animations"][0]["extras"]["motionkb"]["tags"]["actor"], "kim");
  EXPECT_EQ(document["animations"][0]["extras"]["motionkb"]["group"], "studio");

  const std::string csv = temp_.File("walk.csv");
  ASSERT_EQ(
      Motionkb({"export", "studio_walk", "--format", "csv", "--rotation-order", "XYZ", "-o", csv})
          .exit_code,
      0);
  EXPECT_EQ(testing::ReadFile(csv).substr(0, 55),
            "frame,time,joint,rx_deg,ry_deg,rz_deg,tx_m,ty_m,tz_m\n0,");
  const std::string wide = temp_.File("wide.csv");
  ASSERT_EQ(Motionkb({"export", "studio_walk", "--format", "csv", "--layout", "wide", "-o", wide})
                .exit_code,
            0);
  EXPECT_EQ(testing::ReadFile(wide).substr(0, 40), "frame,time,Hips.tx_m,Hips.ty_m,Hips.tz_m");
  ASSERT_EQ(
      Motionkb({"export", "studio_walk", "--format", "bvh", "-o", temp_.File("w.bvh")}).exit_code,
      0);

  // A user mesh from a file.
  auto skeleton_motion = testing::SyntheticClip("m", 2);
  const std::string obj = temp_.File("body.obj");
  {
    const Clip* clips[] = {&skeleton_motion.clip};
    auto body = BuildMannequin(skeleton_motion.skeleton, clips);
    ASSERT_TRUE(body.ok());
    ASSERT_TRUE(WriteBodyMesh(*body, obj).ok());
  }
  const std::string with_mesh = temp_.File("mesh.glb");
  Process meshed = Motionkb({"export", "studio_walk", "--mesh", obj, "-o", with_mesh});
  ASSERT_EQ(meshed.exit_code, 0) << meshed.err;
  Process missing_mesh = Motionkb(
      {"export", "studio_walk", "--mesh", temp_.File("no.obj"), "-o", temp_.File("never.glb")});
  EXPECT_EQ(missing_mesh.exit_code, 1);
  EXPECT_NE(missing_mesh.err.find("no.obj: no such mesh file"), std::string::npos);
  EXPECT_FALSE(fs::exists(temp_.File("never.glb")));

  // Import the GLB and the CSV (naming the clip whose skeleton the table animates) elsewhere.
  const std::string second = temp_.File("second.mkb");
  // A one-clip file is named after the file (walk.glb would be 'walk'): --name keeps the name.
  Process imported = Motionkb({"import", glb, "--name", "studio_walk", "--json"}, second);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  const nlohmann::json report = nlohmann::json::parse(imported.out);
  EXPECT_EQ(report["clips"], 1);
  EXPECT_EQ(report["results"][0]["clips"], nlohmann::json::array({"studio_walk"}));
  Process show = Motionkb({"show", "studio_walk", "--json"}, second);
  ASSERT_EQ(show.exit_code, 0);
  const nlohmann::json clip = nlohmann::json::parse(show.out);
  EXPECT_EQ(clip["group"], "studio");
  EXPECT_EQ(clip["tags"]["actor"], "kim");
  EXPECT_EQ(clip["source_file"], "studio_walk.bvh");
  EXPECT_EQ(clip["skeleton"]["unit_scale"].get<float>(), 0.01f);  // centimetres, as imported
  Process table =
      Motionkb({"import", csv, "--skeleton", "studio_walk", "--group", "tables"}, second);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  Process shown = Motionkb({"show", "walk", "--json"}, second);
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_EQ(nlohmann::json::parse(shown.out)["group"], "tables");
  EXPECT_EQ(nlohmann::json::parse(shown.out)["frames"], 30);
}

TEST_F(GltfCliTest, ExportsAGroupAsOneFileAndRefusesWhatDoesNotFit) {
  ASSERT_EQ(Motionkb({"import", walk_, run_, "--group", "studio"}).exit_code, 0);
  const std::string out = temp_.File("studio.glb");
  Process group = Motionkb({"export", "--group", "studio", "--format", "glb", "-o", out});
  ASSERT_EQ(group.exit_code, 0) << group.err;
  EXPECT_NE(group.err.find("(2 clips of 1 skeleton, 50 frames"), std::string::npos) << group.err;
  auto motions = ReadGltfFile(out);
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  ASSERT_EQ(motions->clips.size(), 2u);
  EXPECT_EQ(motions->clips[0].name, "studio_run");
  EXPECT_EQ(motions->clips[1].name, "studio_walk");
  // Several named clips into one file too.
  ASSERT_EQ(
      Motionkb({"export", "studio_walk", "studio_run", "-o", temp_.File("two.glb")}).exit_code, 0);

  Process bvh =
      Motionkb({"export", "--group", "studio", "--format", "bvh", "-o", temp_.File("x.bvh")});
  EXPECT_EQ(bvh.exit_code, 1);
  EXPECT_NE(bvh.err.find("BVH holds one clip, and 2 were named"), std::string::npos) << bvh.err;
  Process empty = Motionkb({"export", "--group", "nowhere", "--format", "glb", "-o", out});
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.err.find("group 'nowhere' holds no clips"), std::string::npos) << empty.err;
  Process both = Motionkb({"export", "studio_walk", "--group", "studio", "-o", out});
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find("name the clips to export, or one --group"), std::string::npos);
  EXPECT_EQ(Motionkb({"export", "studio_walk", "--format", "fbx"}).exit_code, 2);
  EXPECT_EQ(Motionkb({"export", "studio_walk", "--interpolation", "cubic"}).exit_code, 2);
}

TEST_F(GltfCliTest, ExportsAGltfWithItsBufferInAFileBesideItByOption) {
  ASSERT_EQ(Motionkb({"import", walk_, run_, "--group", "studio"}).exit_code, 0);
  // By default a .gltf embeds its buffer as a data: URI.
  const std::string embedded = temp_.File("embedded.gltf");
  ASSERT_EQ(Motionkb({"export", "studio_walk", "-o", embedded}).exit_code, 0);
  const std::string embedded_uri =
      nlohmann::json::parse(testing::ReadFile(embedded))["buffers"][0]["uri"];
  EXPECT_EQ(embedded_uri.rfind("data:application/octet-stream;base64,", 0), 0u);
  EXPECT_FALSE(fs::exists(temp_.File("embedded.bin")));

  const fs::path folder = temp_.path() / "out";
  fs::create_directories(folder);
  const std::string gltf = (folder / "two clips.gltf").string();
  Process run = Motionkb({"export", "studio_walk", "studio_run", "--format", "gltf",
                          "--external-buffers", "-o", gltf});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string bin = (folder / "two clips.bin").string();
  EXPECT_NE(run.err.find("wrote " + bin + " (the buffer,"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("wrote " + gltf + " (2 clips of 1 skeleton"), std::string::npos);
  const nlohmann::json document = nlohmann::json::parse(testing::ReadFile(gltf));
  ASSERT_EQ(document["buffers"].size(), 1u);
  EXPECT_EQ(document["buffers"][0]["uri"], "two%20clips.bin");
  EXPECT_EQ(document["buffers"][0]["byteLength"], fs::file_size(bin));
  // Our reader follows the URI, and reads the same motion as from the embedded file.
  auto external = ReadGltfFile(gltf);
  ASSERT_TRUE(external.ok()) << external.status().ToString();
  ASSERT_EQ(external->clips.size(), 2u);
  auto inline_file = ReadGltfFile(embedded);
  ASSERT_TRUE(inline_file.ok());
  const Clip& walk =
      external->clips[0].name == "studio_walk" ? external->clips[0] : external->clips[1];
  EXPECT_EQ(walk.rotations, inline_file->clips[0].rotations);
  EXPECT_EQ(walk.root_positions, inline_file->clips[0].root_positions);

  // The option is for .gltf files written to a named file.
  Process glb =
      Motionkb({"export", "studio_walk", "--external-buffers", "-o", temp_.File("x.glb")});
  EXPECT_EQ(glb.exit_code, 1);
  EXPECT_NE(glb.err.find("--external-buffers is for .gltf files"), std::string::npos) << glb.err;
  Process out =
      Motionkb({"export", "studio_walk", "--format", "gltf", "--external-buffers", "-o", "-"});
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_NE(out.err.find("--external-buffers needs -o FILE.gltf"), std::string::npos) << out.err;
  EXPECT_TRUE(out.out.empty());
  EXPECT_FALSE(fs::exists(temp_.File("x.glb")));
}

TEST_F(GltfCliTest, ImportingABadGlbFailsNamingItAndStoresNothing) {
  testing::GltfBuilder b;
  b.AddNode("Hips", {0, 1, 0});
  b.AddChannel(0, "translation", {0.0f, 1.0f, 0.5f}, {0, 0, 0, 1, 1, 1, 2, 2, 2});
  const std::string bad = temp_.Write("bad.glb", b.Glb());
  Process run = Motionkb({"import", bad, walk_});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("failed: " + bad +
                         ": accessor 0 (animation 0 ('anim') sampler 0 input): "
                         "times do not increase at key 2"),
            std::string::npos)
      << run.out;
  Process ls = Motionkb({"ls", "--json"});
  ASSERT_EQ(ls.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(ls.out)["clips"], 1);  // only the BVH
}

TEST_F(GltfCliTest, BenchGltfPrintsMediansAsJson) {
  Process bench = Motionkb({"bench", "gltf", "--frames", "100", "--repeat", "3"});
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  const nlohmann::json out = nlohmann::json::parse(bench.out);
  EXPECT_EQ(out["benchmark"], "gltf");
  EXPECT_EQ(out["statistic"], "median");
  EXPECT_EQ(out["input"]["frames"], 100);
  EXPECT_EQ(out["input"]["joints"], 24);
  EXPECT_EQ(out["imported_frames"], 100);
  EXPECT_GT(out["export_glb_with_mannequin_ms"].get<double>(), 0.0);
  EXPECT_GT(out["import_glb_ms"].get<double>(), 0.0);
}

}  // namespace
}  // namespace motionkb
