// glTF import: sampler evaluation (LINEAR, STEP, CUBICSPLINE per the specification), skins and
// node hierarchies, rest poses from nodes or inverse bind matrices, external buffers, errors
// that name the problem and store nothing, and truncated or bit-flipped GLBs.

#include "importers/gltf_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "app/library_import.h"
#include "base/content_hash.h"
#include "db/library.h"
#include "exporters/gltf_writer.h"
#include "tests/support/gltf_test_fixtures.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::GltfBuilder;

constexpr float kHalfSqrt2 = 0.70710678f;

Result<ImportedMotions> Parse(const std::string& bytes, const GltfImportOptions& options = {}) {
  return ParseGltf(bytes, "test.gltf", "", options);
}

GltfImportOptions AtFps(double fps) {
  GltfImportOptions options;
  options.fps = fps;
  return options;
}

GltfImportOptions SkinNamed(const std::string& name) {
  GltfImportOptions options;
  options.skin = name;
  return options;
}

bool Contains(const std::vector<std::string>& notes, const std::string& part) {
  for (const std::string& note : notes) {
    if (note.find(part) != std::string::npos) return true;
  }
  return false;
}

// Root with two children; no skin: the animated hierarchy is the skeleton.
GltfBuilder SamplerFile() {
  GltfBuilder b;
  const int root = b.AddNode("Root", {0, 1, 0}, {1, 2});
  const int child = b.AddNode("Child", {0, 0.5, 0});
  const int other = b.AddNode("Other", {0.2, 0, 0});
  b.AddChannel(root, "translation", {0.0f, 1.0f}, {0, 0, 0, 3, 0, 0}, "LINEAR", "move", true);
  b.AddChannel(child, "translation", {0.0f, 0.5f}, {0, 1, 0, 0, 2, 0}, "STEP");
  // CUBICSPLINE over [0, 2]: in-tangent, value, out-tangent per key.
  b.AddChannel(other, "translation", {0.0f, 2.0f},
               {9, 9, 9, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 9, 9, 9}, "CUBICSPLINE");
  // 90 degrees about Y over one second.
  b.AddChannel(root, "rotation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, kHalfSqrt2, 0, kHalfSqrt2});
  return b;
}

TEST(GltfReader, LinearStepAndCubicSplineSamplersFollowTheSpecification) {
  auto motions = Parse(SamplerFile().Gltf(), AtFps(4.0));
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  const Skeleton& skeleton = motions->skeleton;
  ASSERT_EQ(skeleton.joint_count(), 3);
  EXPECT_EQ(skeleton.joints[0].name, "Root");
  EXPECT_EQ(skeleton.joints[1].name, "Child");
  EXPECT_EQ(skeleton.joints[1].parent, 0);
  ASSERT_EQ(motions->clips.size(), 1u);
  const Clip& clip = motions->clips[0];
  EXPECT_EQ(clip.name, "move");
  EXPECT_EQ(clip.fps, 4.0);
  ASSERT_EQ(clip.frame_count(), 9);  // 0 to 2 s at 4 fps
  ASSERT_TRUE(clip.has_translations());
  for (int f = 0; f < 9; ++f) {
    const double t = f / 4.0;
    // LINEAR, held after the last key.
    EXPECT_NEAR(clip.root_positions[f].x, 3.0 * std::min(t, 1.0), 1e-6) << f;
    // STEP: the key at or before t.
    EXPECT_NEAR(clip.translations[f * 3 + 1].y, t < 0.5 ? 1.0 : 2.0, 1e-6) << f;
    // CUBICSPLINE: Hermite with the out-tangent (1, 0, 0) scaled by the 2 s interval; a linear
    // reading would give s.
    const double s = t / 2.0;
    const double hermite = (s * s * s - 2 * s * s + s) * 2.0 + (-2 * s * s * s + 3 * s * s);
    EXPECT_NEAR(clip.translations[f * 3 + 2].x, hermite, 1e-5) << f;
    // LINEAR rotations are slerped: 90 degrees * t about Y.
    const double angle = 0.5 * M_PI * std::min(t, 1.0);
    const glm::quat q = clip.rotations[f * 3];
    EXPECT_NEAR(q.w, std::cos(angle / 2), 1e-5) << f;
    EXPECT_NEAR(q.y, std::sin(angle / 2), 1e-5) << f;
  }
  EXPECT_NEAR(clip.translations[2 * 3 + 2].x, 0.4375, 1e-6);  // s = 0.25: linear would be 0.25
}

TEST(GltfReader, SkinJointsGiveTheSkeletonWithRestPosesAndEndSites) {
  GltfBuilder b;
  const int hips = b.AddNode("Hips", {0, 0.9, 0}, {1, 3});
  const int spine = b.AddNode("Spine", {0, 0.2, 0}, {2});
  b.AddNode("Spine_end", {0, 0.3, 0});                   // a leaf below a joint: an end site
  const int leg = b.AddNode("Leg", {0.1, -0.1, 0}, {});  // in the skin, not animated
  b.json()["nodes"][leg]["rotation"] = {0.0, 0.0, 0.38268343, 0.92387953};  // 45 deg about Z
  b.AddNode("Prop", {5, 5, 5});  // animated but outside the skin
  b.json()["skins"] = {{{"name", "hero"}, {"joints", {hips, spine, leg}}}};
  b.AddChannel(hips, "rotation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, 0, 1}, "LINEAR", "idle", true);
  b.AddChannel(spine, "scale", {0.0f, 1.0f}, {1, 1, 1, 2, 2, 2});
  b.AddChannel(4, "translation", {0.0f, 1.0f}, {0, 0, 0, 1, 1, 1});
  auto motions = Parse(b.Glb());
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  const Skeleton& skeleton = motions->skeleton;
  EXPECT_EQ(skeleton.name, "hero");
  ASSERT_EQ(skeleton.joint_count(), 3);
  EXPECT_EQ(skeleton.joints[2].name, "Leg");
  EXPECT_EQ(skeleton.joints[2].offset, glm::vec3(0.1f, -0.1f, 0.0f));
  ASSERT_EQ(skeleton.end_sites.size(), 1u);
  EXPECT_EQ(skeleton.end_sites[0].parent, 1);
  EXPECT_NEAR(skeleton.end_sites[0].offset.y, 0.3f, 1e-7);
  const Clip& clip = motions->clips.at(0);
  EXPECT_EQ(clip.frame_count(), 31);  // extras carry no fps: 30
  EXPECT_FALSE(clip.has_translations());
  // The un-animated joint keeps its node's rest rotation.
  EXPECT_NEAR(clip.rotations[10 * 3 + 2].z, 0.38268343f, 1e-6);
  EXPECT_EQ(clip.root_positions[5], glm::vec3(0.0f, 0.9f, 0.0f));
  EXPECT_TRUE(Contains(motions->notes, "scale tracks on 1 joint(s) ignored (first: 'Spine')"));
  EXPECT_TRUE(Contains(motions->notes, "1 channel(s) animate nodes outside the skeleton"));
}

TEST(GltfReader, SeveralSkinsImportTheFirstAndSaySoOrTheOneNamed) {
  GltfBuilder b;
  const int a = b.AddNode("A_Hips", {0, 1, 0});
  const int c = b.AddNode("B_Hips", {2, 1, 0});
  b.json()["skins"] = {{{"name", "alice"}, {"joints", {a}}}, {{"name", "bob"}, {"joints", {c}}}};
  b.AddChannel(a, "translation", {0.0f, 1.0f}, {0, 1, 0, 1, 1, 0}, "LINEAR", "alice_walk", true);
  b.AddChannel(c, "translation", {0.0f, 1.0f}, {2, 1, 0, 2, 1, 1}, "LINEAR", "bob_walk", true);
  auto first = Parse(b.Gltf());
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->skeleton.joints[0].name, "A_Hips");
  ASSERT_EQ(first->clips.size(), 1u);
  EXPECT_EQ(first->clips[0].name, "alice_walk");
  EXPECT_TRUE(Contains(first->notes, "the file has 2 skins ('alice', 'bob'); imported the first"));
  EXPECT_TRUE(Contains(first->notes, "animation 1 ('bob_walk') animates no joint of the skeleton"));

  auto bob = Parse(b.Gltf(), SkinNamed("bob"));
  ASSERT_TRUE(bob.ok()) << bob.status().ToString();
  ASSERT_EQ(bob->clips.size(), 1u);
  EXPECT_EQ(bob->clips[0].name, "bob_walk");
  EXPECT_EQ(bob->clips[0].root_positions.back(), glm::vec3(2, 1, 1));

  auto nobody = Parse(b.Gltf(), SkinNamed("carol"));
  ASSERT_FALSE(nobody.ok());
  EXPECT_EQ(nobody.status().message(),
            "test.gltf: no skin is named 'carol' (the file has 'alice', 'bob')");
}

TEST(GltfReader, InverseBindMatricesGiveTheRestPoseWhenNoJointNodeStatesOne) {
  GltfBuilder b;
  const int root = b.AddNode("Root", {}, {1});
  const int tip = b.AddNode("Tip");
  // Bind pose: Root at (0, 1, 0), Tip 0.5 above it; inverse bind matrices are the inverses.
  const int ibm = b.AddFloats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1,    0, 1,  //
                               1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1.5f, 0, 1},
                              "MAT4");
  b.json()["skins"] = {{{"joints", {root, tip}}, {"inverseBindMatrices", ibm}}};
  b.AddChannel(tip, "rotation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, 0, 1}, "LINEAR", "bend", true);
  auto motions = Parse(b.Gltf());
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  EXPECT_NEAR(motions->skeleton.joints[0].offset.y, 1.0f, 1e-6);
  EXPECT_NEAR(motions->skeleton.joints[1].offset.y, 0.5f, 1e-6);
  EXPECT_TRUE(Contains(motions->notes, "rest pose comes from the inverse bind matrices"));

  // A singular matrix is an error naming the skin and the joint.
  GltfBuilder singular;
  const int r2 = singular.AddNode("Root", {}, {1});
  const int t2 = singular.AddNode("Tip");
  const int zero = singular.AddFloats(std::vector<float>(32, 0.0f), "MAT4");
  singular.json()["skins"] = {{{"joints", {r2, t2}}, {"inverseBindMatrices", zero}}};
  singular.AddChannel(t2, "rotation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, 0, 1}, "LINEAR", "bend",
                      true);
  auto bad = Parse(singular.Gltf());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(),
            "test.gltf: skin 0 ('') inverse bind matrices: matrix 0 (joint node 0 ('Root')) is not "
            "an invertible affine transform");
}

TEST(GltfReader, InverseBindMatricesThatDisagreeWithTheNodesAreReportedAndTheNodesUsed) {
  GltfBuilder b;
  const int root = b.AddNode("Root", {0, 1, 0}, {1});
  const int tip = b.AddNode("Tip", {0, 0.5, 0});
  // The bind pose puts Tip at y = 1.6, 100 mm above where the nodes put it.
  const int ibm = b.AddFloats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1,    0, 1,  //
                               1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1.6f, 0, 1},
                              "MAT4");
  b.json()["skins"] = {{{"joints", {root, tip}}, {"inverseBindMatrices", ibm}}};
  b.AddChannel(tip, "rotation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, 0, 1}, "LINEAR", "bend", true);
  auto motions = Parse(b.Glb());
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  EXPECT_NEAR(motions->skeleton.joints[1].offset.y, 0.5f, 1e-6);
  EXPECT_TRUE(Contains(motions->notes,
                       "the inverse bind matrices put joint 'Tip' 100.0 mm from its node rest "
                       "position; the nodes' rest pose is used"));
  // Too few matrices for the joints is an error.
  b.json()["accessors"][ibm]["count"] = 1;
  auto few = Parse(b.Glb());
  ASSERT_FALSE(few.ok());
  EXPECT_EQ(few.status().message(),
            "test.gltf: skin 0 ('') inverse bind matrices: 1 matrices for 2 joints");
}

TEST(GltfReader, NodesAboveTheRootMoveTheRoot) {
  GltfBuilder b;
  const int armature = b.AddNode("Armature", {1, 0, -2}, {1});
  b.json()["nodes"][armature]["rotation"] = {0.0, kHalfSqrt2, 0.0, kHalfSqrt2};  // 90 deg about Y
  b.json()["nodes"][armature]["scale"] = {2.0, 2.0, 2.0};
  const int hips = b.AddNode("Hips", {0, 1, 0}, {2});
  const int spine = b.AddNode("Spine", {0, 0, 1});
  b.json()["skins"] = {{{"joints", {hips, spine}}}};
  b.AddChannel(hips, "translation", {0.0f, 1.0f}, {1, 0, 0, 1, 0, 0}, "LINEAR", "a", true);
  auto motions = Parse(b.Gltf());
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  const Clip& clip = motions->clips[0];
  // (1, 0, 0) scaled by 2 and turned 90 degrees about Y is (0, 0, -2); plus (1, 0, -2).
  EXPECT_NEAR(clip.root_positions[0].x, 1.0f, 1e-5);
  EXPECT_NEAR(clip.root_positions[0].z, -4.0f, 1e-5);
  // Child offsets are scaled too.
  EXPECT_NEAR(motions->skeleton.joints[1].offset.z, 2.0f, 1e-6);
  const std::vector<glm::vec3> world = testing::WorldPositions(motions->skeleton, clip);
  // The spine sits 2 m along the turned +Z, which is +X.
  EXPECT_NEAR(world[1].x - world[0].x, 2.0f, 1e-5);
}

TEST(GltfReader, ExternalBuffersAreReadBesideTheFileAndNotOutsideIt) {
  testing::TempDir temp;
  const ImportedMotion source = testing::SyntheticClip("ext_walk", 12);
  GltfCharacter character{"", &source.skeleton, {&source.clip}, nullptr, {}};
  std::string json, bin;
  GltfExportOptions options;
  options.container = GltfContainer::kGltf;
  options.buffer_uri = "ext_walk.bin";
  ASSERT_TRUE(WriteGltf({&character, 1}, options, json, &bin).ok());
  const std::string path = temp.Write("ext_walk.gltf", json);
  temp.Write("ext_walk.bin", bin);
  auto motions = ReadGltfFile(path);
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  EXPECT_LT(testing::MaxWorldDistanceMm(source.skeleton, source.clip, motions->skeleton,
                                        motions->clips[0]),
            0.1);

  fs::create_directory(temp.path() / "inner");
  std::string escaping = json;
  const size_t at = escaping.find("ext_walk.bin");
  escaping.replace(at, 12, "../ext_walk.bin");
  const std::string inner = temp.Write("inner/escape.gltf", escaping);
  auto refused = ReadGltfFile(inner);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message().rfind(inner + ": not a readable glTF file", 0), 0u)
      << refused.status().message();
}

// ----------------------------------------------------------------- errors

struct BadFile {
  const char* what;
  std::function<void(GltfBuilder&)> spoil;
  const char* message;  // a part of the error
};

// Hips -> Spine with a skin and one animation of two channels (accessors 0-3).
GltfBuilder GoodFile() {
  GltfBuilder b;
  const int hips = b.AddNode("Hips", {0, 1, 0}, {1});
  const int spine = b.AddNode("Spine", {0, 0.3, 0});
  b.json()["skins"] = {{{"name", "body"}, {"joints", {hips, spine}}}};
  b.AddChannel(hips, "translation", {0.0f, 0.5f, 1.0f}, {0, 1, 0, 0, 1, 1, 0, 1, 2}, "LINEAR",
               "walk", true);
  b.AddChannel(spine, "rotation", {0.0f, 0.5f, 1.0f}, {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
  return b;
}

TEST(GltfReader, BadFilesFailNamingTheProblemAndStoreNothing) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<BadFile> cases = {
      {"missing accessor",
       [](GltfBuilder& b) { b.json()["animations"][0]["samplers"][1]["output"] = 99; },
       "animation 0 ('walk') sampler 1 output refers to accessor 99, but the file has 4 accessors"},
      {"wrong component type",
       [](GltfBuilder& b) { b.json()["accessors"][3]["componentType"] = 5123; },
       "accessor 3 (animation 0 ('walk') sampler 1 output) has component type UNSIGNED_SHORT "
       "(5123), expected FLOAT or a normalized"},
      {"wrong type", [](GltfBuilder& b) { b.json()["accessors"][1]["type"] = "VEC2"; },
       "accessor 1 (animation 0 ('walk') sampler 0 output) is VEC2, expected VEC3"},
      {"non-increasing times",
       [](GltfBuilder& b) {
         b.json()["animations"][0]["samplers"][0]["input"] =
             b.AddFloats({0.0f, 0.5f, 0.5f}, "SCALAR", true);
       },
       "(animation 0 ('walk') sampler 0 input): times do not increase at key 2 (0.500000 after "
       "0.500000)"},
      {"NaN values",
       [nan](GltfBuilder& b) {
         b.json()["animations"][0]["samplers"][0]["output"] =
             b.AddFloats({0, 1, 0, 0, nan, 1, 0, 1, 2}, "VEC3");
       },
       "(animation 0 ('walk') sampler 0 output) holds NaN at element 1"},
      {"child index out of range", [](GltfBuilder& b) { b.json()["nodes"][1]["children"] = {42}; },
       "node 1 ('Spine') lists child 42, but the file has 2 nodes"},
      {"cyclic hierarchy", [](GltfBuilder& b) { b.json()["nodes"][1]["children"] = {0}; },
       "cyclic hierarchy: node 0 ('Hips') is its own ancestor"},
      {"node with two parents", [](GltfBuilder& b) { b.AddNode("Other", {}, {1}); },
       "node 1 ('Spine') has two parents"},
      {"skin joint out of range",
       [](GltfBuilder& b) {
         b.json()["skins"][0]["joints"] = {0, 50};
       },
       "skin 0 ('body') lists joint node 50, but the file has 2 nodes"},
      {"channel target out of range",
       [](GltfBuilder& b) { b.json()["animations"][0]["channels"][0]["target"]["node"] = 9; },
       "animation 0 channel 0 targets node 9, but the file has 2 nodes"},
      {"accessor past its buffer view",
       [](GltfBuilder& b) { b.json()["accessors"][1]["count"] = 30; },
       "accessor 1 (animation 0 ('walk') sampler 0 output) needs bytes 0 to 360 of buffer view 1, "
       "which has 36"},
      {"buffer view past its buffer",
       [](GltfBuilder& b) { b.json()["bufferViews"][2]["byteOffset"] = 100000; }, "buffer view 2"},
      {"output count", [](GltfBuilder& b) { b.json()["accessors"][3]["count"] = 2; },
       "accessor 3 (animation 0 ('walk') sampler 1 output) has 2 elements for 3 keys"},
      {"cubic count",
       [](GltfBuilder& b) {
         b.json()["animations"][0]["samplers"][1]["interpolation"] = "CUBICSPLINE";
       },
       "has 3 elements for 3 keys (CUBICSPLINE needs three per key)"},
      {"unknown interpolation",
       [](GltfBuilder& b) { b.json()["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH"; },
       "animation 0 ('walk') sampler 0 has interpolation 'SMOOTH'"},
      {"zero quaternion",
       [](GltfBuilder& b) {
         b.json()["animations"][0]["samplers"][1]["output"] =
             b.AddFloats({0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1}, "VEC4");
       },
       "rotation key 1 is a zero quaternion"},
      {"too long",
       [](GltfBuilder& b) {
         b.json()["animations"][0]["samplers"][0]["input"] =
             b.AddFloats({0.0f, 0.5f, 1e6f}, "SCALAR", true);
       },
       "animation 0 ('walk') (1000000.000000 s): 30000001 frames is above the limit of 200000 "
       "(--max-frames)"},
      {"no animations", [](GltfBuilder& b) { b.json().erase("animations"); },
       "the file has no animations"},
  };
  testing::TempDir temp;
  for (const BadFile& bad : cases) {
    SCOPED_TRACE(bad.what);
    GltfBuilder b = GoodFile();
    bad.spoil(b);
    for (const bool binary : {false, true}) {
      const std::string path =
          temp.Write(std::string("bad") + (binary ? ".glb" : ".gltf"), binary ? b.Glb() : b.Gltf());
      const std::string library_path = temp.File("bad.mkb");
      fs::remove(library_path);
      auto library = Library::Open(library_path);
      ASSERT_TRUE(library.ok());
      const ImportReport report = ImportMotionFiles(**library, {path}, {});
      ASSERT_EQ(report.files.size(), 1u);
      EXPECT_FALSE(report.files[0].ok);
      EXPECT_EQ(report.files[0].error.rfind(path + ": ", 0), 0u) << report.files[0].error;
      EXPECT_NE(report.files[0].error.find(bad.message), std::string::npos)
          << report.files[0].error;
      auto clips = (*library)->ListClips();
      ASSERT_TRUE(clips.ok());
      EXPECT_TRUE(clips->empty());
      auto skeletons = (*library)->ListSkeletons();
      ASSERT_TRUE(skeletons.ok());
      EXPECT_TRUE(skeletons->empty());
    }
  }
  // The good file itself imports.
  const std::string good = temp.Write("good.glb", GoodFile().Glb());
  auto motions = ReadGltfFile(good);
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
}

TEST(GltfReader, AFileWhoseSecondClipFailsToStoreStoresNothing) {
  testing::TempDir temp;
  auto library = Library::Open(temp.File("lib.mkb"));
  ASSERT_TRUE(library.ok());
  // "taken" is stored first; the file's second animation has that name.
  const std::string taken_path = temp.Write("taken.glb", [] {
    GltfBuilder b = GoodFile();
    b.json()["animations"][0]["name"] = "taken";
    return b.Glb();
  }());
  ASSERT_TRUE(ImportMotionFiles(**library, {taken_path}, {}).ok());
  GltfBuilder b = GoodFile();
  b.AddChannel(0, "translation", {0.0f, 1.0f}, {0, 1, 0, 0, 2, 0}, "LINEAR", "taken", true);
  const std::string path = temp.Write("two.glb", b.Glb());
  const ImportReport report = ImportMotionFiles(**library, {path}, {});
  ASSERT_EQ(report.files.size(), 1u);
  EXPECT_FALSE(report.files[0].ok);
  EXPECT_NE(report.files[0].error.find("taken"), std::string::npos) << report.files[0].error;
  auto clips = (*library)->ListClips();
  ASSERT_TRUE(clips.ok());
  ASSERT_EQ(clips->size(), 1u);  // "walk" of the failed file was rolled back with it
  EXPECT_EQ(clips->front().name, "taken");
}

// ----------------------------------------------------------------- fuzz

TEST(GltfReader, TruncatedAndBitFlippedGlbsGiveErrorsNotCrashes) {
  const ImportedMotion source = testing::SyntheticClip("fuzz", 6, 30.0, true);
  GltfCharacter character{"", &source.skeleton, {&source.clip}, nullptr, {}};
  std::string glb;
  ASSERT_TRUE(WriteGltf({&character, 1}, {}, glb).ok());
  ASSERT_TRUE(Parse(glb).ok());
  // Every truncation fails: the GLB header states the length.
  int truncations = 0;
  for (size_t length = 0; length < glb.size(); length += 1 + length / 16) {
    auto result = ParseGltf(std::string_view(glb).substr(0, length), "cut.glb", "");
    ASSERT_FALSE(result.ok()) << length;
    EXPECT_EQ(result.status().message().rfind("cut.glb: ", 0), 0u);
    ++truncations;
  }
  // Bit flips either fail with a message or give a valid skeleton and clips.
  std::mt19937 random(20240601);
  int failed = 0, passed = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string flipped = glb;
    const int flips = 1 + trial % 4;
    for (int k = 0; k < flips; ++k) {
      // Half the flips land in the JSON chunk, where structure lives.
      const size_t json_end = 20 + *reinterpret_cast<const uint32_t*>(glb.data() + 12);
      const size_t at = trial % 2 == 0 ? random() % json_end : random() % glb.size();
      flipped[at] = static_cast<char>(flipped[at] ^ (1 << (random() % 8)));
    }
    auto result = ParseGltf(flipped, "flip.glb", "");
    if (result.ok()) {
      ++passed;
      EXPECT_TRUE(result->skeleton.Validate().ok());
      for (const Clip& clip : result->clips) EXPECT_TRUE(clip.Validate(result->skeleton).ok());
    } else {
      ++failed;
      EXPECT_FALSE(result.status().message().empty());
    }
  }
  EXPECT_GT(failed, 100);
  EXPECT_GT(truncations, 50);
  std::printf("fuzz: %d truncations failed; of 1500 bit-flipped files %d failed and %d read\n",
              truncations, failed, passed);
}

}  // namespace
}  // namespace motionkb
