// glTF export: round trips that lose nothing the library knows, several clips and characters in
// one file, the mannequin and user meshes, and the external references: the Khronos validator
// on every kind of file we write, three.js's GLTFLoader playing our files, and our reader on a
// file three.js's GLTFExporter wrote. Bandai clips go BVH -> library -> GLB -> library.

#include "exporters/gltf_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "app/library_export.h"
#include "app/library_import.h"
#include "base/content_hash.h"
#include "bench/bench_gltf.h"
#include "db/library.h"
#include "exporters/mannequin.h"
#include "exporters/mesh_skinning.h"
#include "importers/gltf_reader.h"
#include "motion/forward_kinematics.h"
#include "tests/support/gltf_test_fixtures.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::SyntheticClip;

std::string Write(const std::vector<GltfCharacter>& characters, GltfExportOptions options = {}) {
  std::string out;
  Status written = WriteGltf(characters, options, out);
  EXPECT_TRUE(written.ok()) << written.ToString();
  return out;
}

GltfExportOptions Options(GltfContainer container, GltfInterpolation interpolation) {
  GltfExportOptions options;
  options.container = container;
  options.interpolation = interpolation;
  return options;
}

void ExpectSameSkeleton(const Skeleton& a, const Skeleton& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.unit_scale, b.unit_scale);
  ASSERT_EQ(a.joint_count(), b.joint_count());
  for (int j = 0; j < a.joint_count(); ++j) {
    EXPECT_EQ(a.joints[j].name, b.joints[j].name);
    EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
    EXPECT_EQ(a.joints[j].offset, b.joints[j].offset) << a.joints[j].name;
    ASSERT_EQ(a.joints[j].limits.has_value(), b.joints[j].limits.has_value());
    if (a.joints[j].limits) {
      EXPECT_EQ(a.joints[j].limits->order, b.joints[j].limits->order);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.joints[j].limits->min[k], b.joints[j].limits->min[k], 1e-6);
        EXPECT_NEAR(a.joints[j].limits->max[k], b.joints[j].limits->max[k], 1e-6);
      }
    }
  }
  ASSERT_EQ(a.end_sites.size(), b.end_sites.size());
  for (size_t s = 0; s < a.end_sites.size(); ++s) {
    EXPECT_EQ(a.end_sites[s].parent, b.end_sites[s].parent);
    EXPECT_EQ(a.end_sites[s].offset, b.end_sites[s].offset);
  }
  EXPECT_TRUE(a.SameStructure(b, Library::kSkeletonTolerance));
}

void ExpectSameClip(const Skeleton& as, const Clip& a, const Skeleton& bs, const Clip& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.group, b.group);
  EXPECT_EQ(a.tags, b.tags);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.source_file, b.source_file);
  EXPECT_EQ(a.content_hash, b.content_hash);
  EXPECT_EQ(a.fps, b.fps);
  ASSERT_EQ(a.frame_count(), b.frame_count());
  EXPECT_EQ(a.has_translations(), b.has_translations());
  const double mm = testing::MaxWorldDistanceMm(as, a, bs, b);
  EXPECT_LT(mm, 0.1) << a.name;
  for (size_t i = 0; i < a.rotations.size(); ++i) {
    ASSERT_GT(std::abs(glm::dot(a.rotations[i], b.rotations[i])), 1.0f - 1e-6f) << i;
  }
}

TEST(GltfWriter, RoundTripLosesNothingTheLibraryKnows) {
  for (const bool translations : {false, true}) {
    const ImportedMotion source = SyntheticClip("walk_round_trip", 47, 60.0, translations);
    const GltfCharacter character{"", &source.skeleton, {&source.clip}, nullptr, {}};
    for (const auto container : {GltfContainer::kGlb, GltfContainer::kGltf}) {
      for (const auto interpolation : {GltfInterpolation::kLinear, GltfInterpolation::kStep}) {
        SCOPED_TRACE(::testing::Message() << "translations " << translations << " container "
                                          << static_cast<int>(container) << " interpolation "
                                          << static_cast<int>(interpolation));
        const std::string bytes = Write({character}, Options(container, interpolation));
        if (container == GltfContainer::kGlb) {
          EXPECT_EQ(bytes.substr(0, 4), "glTF");
        } else {
          EXPECT_EQ(bytes.front(), '{');
        }
        auto motions = ParseGltf(bytes, "walk.glb", "");
        ASSERT_TRUE(motions.ok()) << motions.status().ToString();
        EXPECT_TRUE(motions->notes.empty()) << motions->notes.front();
        ExpectSameSkeleton(source.skeleton, motions->skeleton);
        ASSERT_EQ(motions->clips.size(), 1u);
        ExpectSameClip(source.skeleton, source.clip, motions->skeleton, motions->clips[0]);
      }
    }
  }
}

TEST(GltfWriter, AnEditedMotionNoLongerClaimsItsOriginalSource) {
  const ImportedMotion source = SyntheticClip("walk_edit", 20);
  std::string glb = Write({{"", &source.skeleton, {&source.clip}, nullptr, {}}});
  // The last four bytes of the BIN chunk are the root's last z position: move it 1 cm.
  float z;
  std::memcpy(&z, glb.data() + glb.size() - 4, 4);
  ASSERT_NEAR(z, source.clip.root_positions.back().z, 1e-7);
  z += 0.01f;
  std::memcpy(glb.data() + glb.size() - 4, &z, 4);
  auto motions = ParseGltf(glb, "edited.glb", "");
  ASSERT_TRUE(motions.ok()) << motions.status().ToString();
  const Clip& clip = motions->clips[0];
  EXPECT_EQ(clip.source_file, "edited.glb");
  EXPECT_EQ(clip.content_hash, ContentHash(glb));
  EXPECT_EQ(clip.group, source.clip.group);  // the other facts stay
  EXPECT_NEAR(clip.root_positions.back().z, source.clip.root_positions.back().z + 0.01f, 1e-6);

  // Resampled at another rate, the frames are not the ones written either.
  std::string original = Write({{"", &source.skeleton, {&source.clip}, nullptr, {}}});
  GltfImportOptions at60;
  at60.fps = 60.0;
  auto resampled = ParseGltf(original, "resampled.glb", "", at60);
  ASSERT_TRUE(resampled.ok());
  EXPECT_EQ(resampled->clips[0].frame_count(), 39);
  EXPECT_EQ(resampled->clips[0].source_file, "resampled.glb");
}

TEST(GltfWriter, SeveralClipsOfOneSkeletonAndSeveralCharactersShareOneScene) {
  const ImportedMotion a1 = SyntheticClip("a_walk", 30);
  ImportedMotion a2 = SyntheticClip("a_run", 50, 30.0);
  for (glm::vec3& p : a2.clip.root_positions) p.z *= 2.0f;
  ImportedMotion b = MakeBenchmarkClip(40);
  b.clip.group = "bench";
  const std::string glb = Write({{"alice", &a1.skeleton, {&a1.clip, &a2.clip}, nullptr, {}},
                                 {"bob", &b.skeleton, {&b.clip}, nullptr, {}}});
  auto alice = ParseGltf(glb, "scene.glb", "");
  ASSERT_TRUE(alice.ok()) << alice.status().ToString();
  ExpectSameSkeleton(a1.skeleton, alice->skeleton);
  ASSERT_EQ(alice->clips.size(), 2u);
  ExpectSameClip(a1.skeleton, a1.clip, alice->skeleton, alice->clips[0]);
  ExpectSameClip(a2.skeleton, a2.clip, alice->skeleton, alice->clips[1]);
  ASSERT_FALSE(alice->notes.empty());
  EXPECT_EQ(alice->notes[0],
            "the file has 2 skins ('alice', 'bob'); imported the first, 'alice' (choose another "
            "by name)");
  GltfImportOptions options;
  options.skin = "bob";
  auto bob = ParseGltf(glb, "scene.glb", "", options);
  ASSERT_TRUE(bob.ok()) << bob.status().ToString();
  ExpectSameSkeleton(b.skeleton, bob->skeleton);
  ASSERT_EQ(bob->clips.size(), 1u);
  ExpectSameClip(b.skeleton, b.clip, bob->skeleton, bob->clips[0]);
}

// Twice the signed volume enclosed, summed over triangles (positive when they face outward).
double SignedVolume(const BodyMesh& body) {
  double volume = 0.0;
  for (size_t i = 0; i < body.indices.size(); i += 3) {
    const glm::dvec3 a = body.positions[body.indices[i]], b = body.positions[body.indices[i + 1]],
                     c = body.positions[body.indices[i + 2]];
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return volume;
}

TEST(GltfWriter, TheMannequinIsARigidOutwardFacingBodyOfTheBonesThatDoNotStretch) {
  const ImportedMotion still = SyntheticClip("still", 10);
  const Clip* clips[] = {&still.clip};
  auto body = BuildMannequin(still.skeleton, clips);
  ASSERT_TRUE(body.ok()) << body.status().ToString();
  EXPECT_TRUE(body->Validate(5).ok());
  EXPECT_GT(SignedVolume(*body), 0.0);
  std::vector<int> per_joint(5, 0);
  for (size_t v = 0; v < body->vertex_count(); ++v) {
    EXPECT_EQ(body->weights[v], glm::vec4(1, 0, 0, 0));
    ++per_joint[body->joints[v][0]];
  }
  for (int j = 0; j < 5; ++j) EXPECT_GT(per_joint[j], 0) << j;
  // Each vertex normal points the way its faces do.
  for (size_t i = 0; i < body->indices.size(); i += 3) {
    const glm::vec3 a = body->positions[body->indices[i]],
                    b = body->positions[body->indices[i + 1]],
                    c = body->positions[body->indices[i + 2]];
    const glm::vec3 face = glm::cross(b - a, c - a);
    if (glm::length(face) < 1e-9f) continue;
    EXPECT_GT(glm::dot(face, body->normals[body->indices[i]]), 0.0f) << i;
  }

  // Every joint's translation moves in this clip: only the end-site bones can be drawn.
  const ImportedMotion stretching = SyntheticClip("stretch", 10, 30.0, true);
  const Clip* stretch[] = {&stretching.clip};
  auto partial = BuildMannequin(stretching.skeleton, stretch);
  ASSERT_TRUE(partial.ok());
  std::vector<bool> used(5, false);
  for (const auto& j : partial->joints) used[j[0]] = true;
  EXPECT_EQ(used, (std::vector<bool>{false, false, true, true, true}));

  Skeleton point = still.skeleton;
  point.name = "point";
  point.joints.resize(1);
  point.end_sites.clear();
  auto none = BuildMannequin(point, {});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().message(),
            "skeleton 'point' has no bone of 1 mm or more to build a "
            "mannequin from");
}

TEST(GltfWriter, UserMeshesInEveryFormatAreBoundToTheNearestBones) {
  testing::TempDir temp;
  const ImportedMotion motion = SyntheticClip("mesh", 5);
  const Clip* clips[] = {&motion.clip};
  auto mannequin = BuildMannequin(motion.skeleton, clips);
  ASSERT_TRUE(mannequin.ok());
  for (const std::string ext : {".obj", ".ply", ".off", ".stl"}) {
    SCOPED_TRACE(ext);
    const std::string path = temp.File("body" + ext);
    ASSERT_TRUE(WriteBodyMesh(*mannequin, path).ok());
    auto body = ReadBodyMesh(path, motion.skeleton);
    ASSERT_TRUE(body.ok()) << body.status().ToString();
    EXPECT_TRUE(body->Validate(5).ok());
    EXPECT_EQ(body->indices.size(), mannequin->indices.size());
    size_t blended = 0;
    for (size_t v = 0; v < body->vertex_count(); ++v) {
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) sum += body->weights[v][k];
      EXPECT_NEAR(sum, 1.0f, 1e-6);
      if (body->weights[v][1] > 0.0f) ++blended;
    }
    EXPECT_GT(blended, 0u);
  }
  // OBJ keeps the vertex order: most vertices' strongest joint is the one the mannequin used.
  auto obj = ReadBodyMesh(temp.File("body.obj"), motion.skeleton);
  ASSERT_TRUE(obj.ok());
  ASSERT_EQ(obj->vertex_count(), mannequin->vertex_count());
  size_t agree = 0;
  for (size_t v = 0; v < obj->vertex_count(); ++v)
    agree += obj->joints[v][0] == mannequin->joints[v][0];
  // (Ring vertices at a joint are as near the bone that ends there as the one that starts.)
  EXPECT_GT(agree, obj->vertex_count() / 2) << agree << " of " << obj->vertex_count();

  // A point beside the middle of a bone belongs mostly to the bone's near joint, and a point
  // beside a joint is shared between the bones that meet there.
  const std::vector<glm::vec3> rest = RestPositions(motion.skeleton);
  BodyMesh points;
  for (int j = 1; j < 5; ++j) {
    const int p = motion.skeleton.joints[j].parent;
    points.positions.push_back(0.5f * (rest[p] + rest[j]) + glm::vec3(0.0f, 0.0f, 0.01f));
  }
  points.positions.push_back(rest[1] + glm::vec3(0.0f, 0.0f, 0.01f));  // Spine, between bones
  ASSERT_TRUE(BindToSkeleton(motion.skeleton, {}, points).ok());
  for (int j = 1; j < 5; ++j) {
    EXPECT_EQ(points.joints[j - 1][0], motion.skeleton.joints[j].parent) << j;
    EXPECT_GT(points.weights[j - 1][0], 0.5f) << j;
  }
  EXPECT_GT(points.weights[4][1], 0.3f);  // Hips and Spine both

  auto fbx = ReadBodyMesh(temp.File("body.fbx"), motion.skeleton);
  ASSERT_FALSE(fbx.ok());
  EXPECT_EQ(fbx.status().message(), temp.File("body.fbx") +
                                        ": not a mesh format motionkb reads "
                                        "(expected .obj, .ply, .off or .stl)");
  auto missing = ReadBodyMesh(temp.File("missing.obj"), motion.skeleton);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), temp.File("missing.obj") + ": no such mesh file");
  const std::string garbage = temp.Write("garbage.off", "OFF\n3 1 0\n0 0 0\n1 0\n");
  auto broken = ReadBodyMesh(garbage, motion.skeleton);
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.status().message().rfind(garbage + ": ", 0), 0u);
}

// ----------------------------------------------------------------- Bandai and references

// The world positions of `skeleton` playing `clip` at time t, frames interpolated as a LINEAR
// glTF sampler does (slerp, lerp), clamped to the clip.
std::vector<glm::vec3> PoseAt(const Skeleton& skeleton, const Clip& clip, double t) {
  const int joints = skeleton.joint_count();
  const double x = std::clamp(t * clip.fps, 0.0, static_cast<double>(clip.frame_count() - 1));
  const int f = std::min(static_cast<int>(std::floor(x)), clip.frame_count() - 1);
  const int g = std::min(f + 1, clip.frame_count() - 1);
  const float u = static_cast<float>(x - f);
  std::vector<int> parents(joints);
  std::vector<glm::quat> rotations(joints);
  std::vector<glm::vec3> translations(joints);
  for (int j = 0; j < joints; ++j) {
    parents[j] = skeleton.joints[j].parent;
    rotations[j] = glm::slerp(clip.rotations[static_cast<size_t>(f) * joints + j],
                              clip.rotations[static_cast<size_t>(g) * joints + j], u);
    translations[j] =
        glm::mix(clip.LocalTranslation(skeleton, f, j), clip.LocalTranslation(skeleton, g, j), u);
  }
  std::vector<JointTransform> world(joints);
  LocalToWorld(parents, rotations, translations, world);
  std::vector<glm::vec3> out(joints);
  for (int j = 0; j < joints; ++j) out[j] = world[j].position;
  return out;
}

// Twenty Bandai clips spread over the set, imported once into a library for the tests below.
class BandaiGltfTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto dir = testing::BandaiDir();
    if (!dir) return;
    std::vector<std::string> all;
    for (const auto& entry : fs::directory_iterator(*dir)) {
      if (entry.path().extension() == ".bvh") all.push_back(entry.path().string());
    }
    std::sort(all.begin(), all.end());
    std::vector<std::string> chosen;
    for (size_t i = 0; i < 20; ++i) chosen.push_back(all[i * all.size() / 20]);
    temp_ = new testing::TempDir();
    auto library = Library::Open(temp_->File("bandai.mkb"));
    ASSERT_TRUE(library.ok());
    library_ = library->release();
    ImportOptions options;
    options.group = "bandai";
    const ImportReport report = ImportMotionFiles(*library_, chosen, options);
    ASSERT_TRUE(report.ok());
    ASSERT_EQ(report.clips, 20);
  }
  static void TearDownTestSuite() {
    delete library_;
    library_ = nullptr;
    delete temp_;
    temp_ = nullptr;
  }
  void SetUp() override {
    if (library_ == nullptr) GTEST_SKIP() << testing::MocapSkipMessage();
  }
  static std::vector<ClipInfo> Clips() {
    auto clips = library_->ListClips();
    EXPECT_TRUE(clips.ok());
    return clips.ok() ? *clips : std::vector<ClipInfo>{};
  }
  static ExportOptions GlbOptions(const std::string& mesh) {
    ExportOptions options;
    options.format = ExportFormat::kGlb;
    options.mesh = mesh;
    return options;
  }

  static testing::TempDir* temp_;
  static Library* library_;
};
testing::TempDir* BandaiGltfTest::temp_ = nullptr;
Library* BandaiGltfTest::library_ = nullptr;

TEST_F(BandaiGltfTest, BvhToLibraryToGlbToLibraryKeepsEveryJointWithinATenthOfAMillimetre) {
  auto second = Library::Open(temp_->File("second.mkb"));
  ASSERT_TRUE(second.ok());
  double worst = 0.0;
  int64_t frames = 0;
  for (const ClipInfo& info : Clips()) {
    auto exported = ExportClips(*library_, {info.name}, "", GlbOptions("none"));
    ASSERT_TRUE(exported.ok()) << exported.status().ToString();
    const std::string path = temp_->Write(info.name + ".glb", exported->bytes);
    const ImportReport report = ImportMotionFiles(**second, {path}, {});
    ASSERT_TRUE(report.ok()) << report.files[0].error;
    auto back_info = (*second)->FindClip(info.name);
    ASSERT_TRUE(back_info.ok());
    auto original = library_->ReadClip(info.id);
    auto back = (*second)->ReadClip(back_info->id);
    auto skeleton = library_->GetSkeleton(info.skeleton_id);
    auto back_skeleton = (*second)->GetSkeleton(back_info->skeleton_id);
    ASSERT_TRUE(original.ok() && back.ok() && skeleton.ok() && back_skeleton.ok());
    ExpectSameSkeleton(*skeleton, *back_skeleton);
    EXPECT_EQ(back_info->group, "bandai");
    EXPECT_EQ(back_info->source_file, info.source_file);
    EXPECT_EQ(back_info->content_hash, info.content_hash);
    EXPECT_EQ(back_info->fps, info.fps);
    const double mm = testing::MaxWorldDistanceMm(*skeleton, *original, *back_skeleton, *back);
    EXPECT_LT(mm, 0.1) << info.name;
    worst = std::max(worst, mm);
    frames += original->frame_count();
  }
  std::printf(
      "BVH -> library -> GLB -> library: 20 Bandai clips, %lld frames, worst joint "
      "distance %.6f mm\n",
      static_cast<long long>(frames), worst);
}

TEST_F(BandaiGltfTest, TheKhronosValidatorFindsNoErrorsOrWarningsInAnythingWeWrite) {
  const fs::path dir = temp_->path() / "validate";
  fs::create_directories(dir);
  auto put = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
  };
  // Synthetic: every option, a one-frame clip, several clips, several characters, user mesh.
  const ImportedMotion plain = SyntheticClip("plain", 40);
  const ImportedMotion stretchy = SyntheticClip("stretchy", 40, 24.0, true);
  const ImportedMotion single = SyntheticClip("single", 1);
  const ImportedMotion bench = MakeBenchmarkClip(300);
  std::vector<BodyMesh> bodies;
  bodies.reserve(8);
  auto mannequin = [&](const ImportedMotion& m) {
    const Clip* clips[] = {&m.clip};
    auto body = BuildMannequin(m.skeleton, clips);
    EXPECT_TRUE(body.ok());
    bodies.push_back(*body);
    return &bodies.back();
  };
  const BodyMesh* plain_body = mannequin(plain);
  const BodyMesh* stretchy_body = mannequin(stretchy);
  const BodyMesh* bench_body = mannequin(bench);
  ASSERT_TRUE(WriteBodyMesh(*plain_body, temp_->File("user.obj")).ok());
  auto user = ReadBodyMesh(temp_->File("user.obj"), plain.skeleton);
  ASSERT_TRUE(user.ok());
  for (const auto interpolation : {GltfInterpolation::kLinear, GltfInterpolation::kStep}) {
    const std::string suffix = interpolation == GltfInterpolation::kStep ? "_step" : "";
    put("plain" + suffix + ".glb", Write({{"", &plain.skeleton, {&plain.clip}, plain_body, {}}},
                                         Options(GltfContainer::kGlb, interpolation)));
    put("plain_none" + suffix + ".gltf", Write({{"", &plain.skeleton, {&plain.clip}, nullptr, {}}},
                                               Options(GltfContainer::kGltf, interpolation)));
    put("stretchy" + suffix + ".glb",
        Write({{"", &stretchy.skeleton, {&stretchy.clip}, stretchy_body, {}}},
              Options(GltfContainer::kGlb, interpolation)));
  }
  put("single.glb", Write({{"", &single.skeleton, {&single.clip}, nullptr, {}}}));
  put("user_mesh.glb", Write({{"", &plain.skeleton, {&plain.clip}, &*user, {}}}));
  put("scene.glb", Write({{"alice", &plain.skeleton, {&plain.clip, &stretchy.clip}, plain_body, {}},
                          {"bob", &bench.skeleton, {&bench.clip}, bench_body, {}},
                          {"carol", &single.skeleton, {&single.clip}, nullptr, {}}}));
  {
    GltfExportOptions external;
    external.container = GltfContainer::kGltf;
    external.buffer_uri = "external.bin";
    std::string json, bin;
    const GltfCharacter character{"", &bench.skeleton, {&bench.clip}, bench_body, {}};
    ASSERT_TRUE(WriteGltf({&character, 1}, external, json, &bin).ok());
    put("external.gltf", json);
    put("external.bin", bin);
  }
  // Bandai: each clip with and without the mannequin, and the whole group as one scene.
  int bandai = 0;
  for (const ClipInfo& info : Clips()) {
    for (const std::string mesh : {"mannequin", "none"}) {
      auto exported = ExportClips(*library_, {info.name}, "", GlbOptions(mesh));
      ASSERT_TRUE(exported.ok()) << exported.status().ToString();
      put("bandai_" + info.name + "_" + mesh + ".glb", exported->bytes);
      ++bandai;
    }
  }
  auto group = ExportClips(*library_, {}, "bandai", GlbOptions("mannequin"));
  ASSERT_TRUE(group.ok()) << group.status().ToString();
  EXPECT_EQ(group->clips, 20);
  std::printf("the bandai group holds %d skeletons: one character each in the scene\n",
              group->characters);
  put("bandai_group.glb", group->bytes);

  nlohmann::json report;
  std::string why;
  if (!testing::RunNodeScript("validate_gltf.mjs", {dir.string()}, {"gltf-validator"}, &report,
                              &why)) {
    GTEST_SKIP() << why;
  }
  ASSERT_EQ(report["files"].size(), 11u + 2u * 20u);
  for (const auto& file : report["files"]) {
    EXPECT_EQ(file["errors"], 0) << file.dump();
    EXPECT_EQ(file["warnings"], 0) << file.dump();
  }
  EXPECT_EQ(bandai, 40);
}

TEST_F(BandaiGltfTest, ThreeJsPlaysOurFilesAsWeMeantThem) {
  const fs::path dir = temp_->path() / "three";
  fs::create_directories(dir);
  // A scene of two characters and three clips, and two Bandai clips with the mannequin.
  const ImportedMotion plain = SyntheticClip("plain", 40);
  const ImportedMotion stretchy = SyntheticClip("stretchy", 40, 24.0, true);
  const ImportedMotion bench = MakeBenchmarkClip(90);
  struct Character {
    const Skeleton* skeleton;
    std::vector<const Clip*> clips;
    int end_sites;
    bool body;
  };
  std::map<std::string, std::vector<Character>> files;
  {
    const Clip* a[] = {&plain.clip};
    auto body = BuildMannequin(plain.skeleton, a);
    ASSERT_TRUE(body.ok());
    std::ofstream(dir / "scene.glb", std::ios::binary)
        << Write({{"alice", &plain.skeleton, {&plain.clip, &stretchy.clip}, &*body, {}},
                  {"bob", &bench.skeleton, {&bench.clip}, nullptr, {}}});
    files["scene.glb"] = {{&plain.skeleton, {&plain.clip, &stretchy.clip}, 3, true},
                          {&bench.skeleton, {&bench.clip}, 5, false}};
  }
  std::vector<std::unique_ptr<Skeleton>> skeletons;
  std::vector<std::unique_ptr<Clip>> clips;
  const std::vector<ClipInfo> infos = Clips();
  for (const ClipInfo* info : {&infos[3], &infos[15]}) {
    auto exported = ExportClips(*library_, {info->name}, "", GlbOptions("mannequin"));
    ASSERT_TRUE(exported.ok());
    std::ofstream(dir / (info->name + ".glb"), std::ios::binary) << exported->bytes;
    skeletons.push_back(std::make_unique<Skeleton>(*library_->GetSkeleton(info->skeleton_id)));
    clips.push_back(std::make_unique<Clip>(*library_->ReadClip(info->id)));
    files[info->name + ".glb"] = {{skeletons.back().get(),
                                   {clips.back().get()},
                                   static_cast<int>(skeletons.back()->end_sites.size()),
                                   true}};
  }
  const std::vector<double> times = {0.0, 0.25, 0.51, 1.0, 1.2345, 5.0};
  std::string time_list;
  for (double t : times) time_list += (time_list.empty() ? "" : ",") + std::to_string(t);
  std::vector<std::string> args = {"--times", time_list};
  for (const auto& [name, characters] : files) args.push_back((dir / name).string());
  nlohmann::json result;
  std::string why;
  if (!testing::RunNodeScript("gltf_world_positions.mjs", args, {"three"}, &result, &why)) {
    GTEST_SKIP() << why;
  }
  double worst = 0.0;
  int compared = 0;
  ASSERT_EQ(result["files"].size(), files.size());
  for (const auto& file : result["files"]) {
    const std::string name = fs::path(file["file"].get<std::string>()).filename().string();
    const std::vector<Character>& characters = files.at(name);
    // Node indices: each character's joints, then its end sites, then its body's node.
    std::map<int, std::pair<int, int>> joint_of_node;  // node -> (character, joint)
    int node = 0;
    std::vector<const Clip*> animations;
    for (size_t c = 0; c < characters.size(); ++c) {
      for (int j = 0; j < characters[c].skeleton->joint_count(); ++j) {
        joint_of_node[node++] = {static_cast<int>(c), j};
      }
      node += characters[c].end_sites + (characters[c].body ? 1 : 0);
      for (const Clip* clip : characters[c].clips) animations.push_back(clip);
    }
    ASSERT_EQ(file["animations"].size(), animations.size()) << name;
    for (size_t a = 0; a < animations.size(); ++a) {
      const auto& animation = file["animations"][a];
      EXPECT_EQ(animation["name"], animations[a]->name);
      int character = 0;
      for (size_t c = 0; c < characters.size(); ++c) {
        for (const Clip* clip : characters[c].clips) {
          if (clip == animations[a]) character = static_cast<int>(c);
        }
      }
      const Skeleton& skeleton = *characters[character].skeleton;
      for (const auto& sample : animation["samples"]) {
        const std::vector<glm::vec3> ours =
            PoseAt(skeleton, *animations[a], sample["time"].get<double>());
        for (const auto& n : sample["nodes"]) {
          const auto it = joint_of_node.find(n["node"].get<int>());
          ASSERT_NE(it, joint_of_node.end());
          if (it->second.first != character) continue;  // another character's joint
          // three.js makes repeated names unique ("Hips_1" for the second character's Hips).
          EXPECT_EQ(n["name"].get<std::string>().rfind(skeleton.joints[it->second.second].name, 0),
                    0u);
          const glm::vec3 theirs(n["position"][0].get<float>(), n["position"][1].get<float>(),
                                 n["position"][2].get<float>());
          const double mm = 1000.0 * glm::length(theirs - ours[it->second.second]);
          worst = std::max(worst, mm);
          ++compared;
          EXPECT_LT(mm, 0.1) << name << " " << animations[a]->name << " t=" << sample["time"]
                             << " joint " << skeleton.joints[it->second.second].name;
        }
      }
    }
  }
  EXPECT_GT(compared, 400);
  std::printf("three.js GLTFLoader + AnimationMixer: %d joint positions compared, worst %.6f mm\n",
              compared, worst);
}

TEST(GltfWriter, ImportsWhatThreeJsGltfExporterWroteFromAKnownAnimation) {
  testing::TempDir temp;
  nlohmann::json written;
  std::string why;
  if (!testing::RunNodeScript("make_gltf_with_three.mjs", {temp.path().string()}, {"three"},
                              &written, &why)) {
    GTEST_SKIP() << why;
  }
  EXPECT_EQ(written["written"].size(), 3u);
  std::ifstream in(temp.path() / "expected.json");
  const nlohmann::json expected = nlohmann::json::parse(in);
  GltfImportOptions options;
  options.fps = expected["fps"].get<double>();
  double worst = 0.0;
  for (const auto& [file, clips] : expected["files"].items()) {
    SCOPED_TRACE(file);
    auto motions = ReadGltfFile((temp.path() / file).string(), options);
    ASSERT_TRUE(motions.ok()) << motions.status().ToString();
    EXPECT_EQ(motions->skeleton.joint_count(), 6);
    bool noted_scale = false;
    for (const std::string& note : motions->notes) {
      noted_scale =
          noted_scale || note.find("scale tracks on 1 joint(s) ignored") != std::string::npos;
    }
    EXPECT_TRUE(noted_scale);
    ASSERT_EQ(motions->clips.size(), clips.size());
    for (const Clip& clip : motions->clips) {
      SCOPED_TRACE(clip.name);
      ASSERT_TRUE(clips.contains(clip.name));
      const auto& want = clips[clip.name];
      ASSERT_EQ(clip.frame_count(), want["frames"].get<int>());
      const std::vector<glm::vec3> ours = testing::WorldPositions(motions->skeleton, clip);
      for (const auto& [joint, positions] : want["positions"].items()) {
        const int j = motions->skeleton.FindJoint(joint);
        ASSERT_GE(j, 0) << joint;
        for (int f = 0; f < clip.frame_count(); ++f) {
          const glm::vec3 theirs(positions[f][0].get<float>(), positions[f][1].get<float>(),
                                 positions[f][2].get<float>());
          const double mm = 1000.0 * glm::length(theirs - ours[static_cast<size_t>(f) * 6 + j]);
          worst = std::max(worst, mm);
          EXPECT_LT(mm, 0.1) << joint << " frame " << f;
        }
      }
    }
  }
  std::printf("three.js GLTFExporter files: worst joint distance %.6f mm\n", worst);
}

}  // namespace
}  // namespace motionkb
