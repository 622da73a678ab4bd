// The real motion-capture set: every file imports, frame counts match the headers, and every
// clip survives export and re-import. Skips (saying why) when the data set is absent.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/library_import.h"
#include "exporters/bvh_writer.h"
#include "importers/bvh_reader.h"
#include "motion/forward_kinematics.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The "Frames:" header, read with plain string search rather than the importer.
int HeaderFrames(const std::string& text) {
  const size_t at = text.find("Frames:");
  return at == std::string::npos ? -1 : std::stoi(text.substr(at + 7));
}

std::vector<fs::path> BandaiFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The angle of the rotation taking a to b, in radians, accurate near zero (acos of a dot
// product is not: float resolution near 1 alone is ~7e-4 rad).
float AngleBetween(const glm::quat& a, const glm::quat& b) {
  const glm::dquat d = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
  return static_cast<float>(2.0 *
                            std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w)));
}

TEST(Bandai, EveryFileImportsWithHeaderFrameCounts) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  const std::vector<fs::path> files = BandaiFiles(dir);
  ASSERT_EQ(files.size(), 174u);
  TempDir temp;
  const std::string library_path = temp.File("bandai.mkb");
  {
    auto library = Library::Open(library_path);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    ImportOptions options;
    options.name_pattern = *NamePattern::Parse("dataset-1_{group}_{style}_{_}");
    const ImportReport report =
        ImportMotionFiles(**library, CollectMotionFiles({dir.string()}), options);
    for (const FileReport& file : report.files) EXPECT_TRUE(file.ok) << file.error;
    EXPECT_EQ(report.clips, 174);
    EXPECT_EQ(report.failed, 0);
    EXPECT_EQ(report.frames, 31914);  // the data set's README
  }
  // Reopened: every clip is there with the frame count its file declares.
  auto library = Library::Open(library_path, {.create_if_missing = false});
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  for (const fs::path& file : files) {
    auto info = (*library)->FindClip(file.stem().string());
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    EXPECT_EQ(info->frame_count, HeaderFrames(ReadText(file))) << file;
    EXPECT_EQ(info->fps, 30.0);
    EXPECT_EQ(info->source_file, file.filename().string());
    const std::string stem = file.stem().string();
    const std::string content = stem.substr(10, stem.find('_', 10) - 10);
    EXPECT_EQ(info->group, content) << stem;
    EXPECT_EQ(info->tags.count("style"), 1u) << stem;
  }
  auto tree = (*library)->GroupTree("");
  ASSERT_TRUE(tree.ok());
  EXPECT_EQ(tree->clips, 174);
  EXPECT_EQ(tree->frames, 31914);
  auto check = (*library)->Check();
  ASSERT_TRUE(check.ok());
  EXPECT_TRUE(check->ok()) << (check->problems.empty() ? "" : check->problems.front());
}

// Import -> export -> import reproduces every channel and every joint's world position.
void ExpectRoundTrip(const fs::path& file, EulerOrder order) {
  BvhReader reader;
  auto first = reader.ReadFile(file.string());
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  std::string text;
  ASSERT_TRUE(WriteBvh(first->skeleton, first->clip, {.rotation_order = order}, text).ok());
  auto second = reader.Parse(text, file.string() + " (exported)");
  ASSERT_TRUE(second.ok()) << second.status().ToString();

  const Skeleton& s1 = first->skeleton;
  const Clip& c1 = first->clip;
  const Clip& c2 = second->clip;
  ASSERT_EQ(second->skeleton.joint_count(), s1.joint_count());
  ASSERT_EQ(c2.frame_count(), c1.frame_count());
  EXPECT_EQ(second->skeleton.unit_scale, s1.unit_scale);
  EXPECT_EQ(c2.fps, c1.fps);
  for (int j = 0; j < s1.joint_count(); ++j) {
    EXPECT_EQ(second->skeleton.joints[j].name, s1.joints[j].name);
  }
  const int joints = s1.joint_count();
  float worst_angle = 0.0f, worst_translation = 0.0f, worst_world = 0.0f;
  for (int f = 0; f < c1.frame_count(); ++f) {
    for (int j = 0; j < joints; ++j) {
      const size_t k = static_cast<size_t>(f) * joints + j;
      worst_angle = std::max(worst_angle, AngleBetween(c1.rotations[k], c2.rotations[k]));
      worst_translation = std::max(
          worst_translation,
          glm::length(c1.LocalTranslation(s1, f, j) - c2.LocalTranslation(second->skeleton, f, j)));
    }
  }
  std::vector<JointTransform> w1(static_cast<size_t>(c1.frame_count()) * joints);
  std::vector<JointTransform> w2(w1.size());
  ASSERT_TRUE(ComputeWorldPoses(s1, c1, w1).ok());
  ASSERT_TRUE(ComputeWorldPoses(second->skeleton, c2, w2).ok());
  for (size_t i = 0; i < w1.size(); ++i) {
    worst_world = std::max(worst_world, glm::length(w1[i].position - w2[i].position));
  }
  EXPECT_LT(worst_angle, 1e-4f) << file << " " << EulerOrderName(order);
  EXPECT_LT(worst_translation, 1e-5f) << file << " " << EulerOrderName(order);
  EXPECT_LT(worst_world, 1e-5f) << file << " " << EulerOrderName(order);  // 0.01 mm
}

TEST(Bandai, EveryFileRoundTripsThroughBvhExport) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (const fs::path& file : BandaiFiles(dir)) ExpectRoundTrip(file, EulerOrder::kZXY);
}

TEST(Bandai, RoundTripsInEveryRotationOrder) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  for (EulerOrder order : {EulerOrder::kXYZ, EulerOrder::kXZY, EulerOrder::kYXZ, EulerOrder::kYZX,
                           EulerOrder::kZXY, EulerOrder::kZYX}) {
    ExpectRoundTrip(dir / "dataset-1_walk_normal_001.bvh", order);
    ExpectRoundTrip(dir / "dataset-1_dance-short_normal_001.bvh", order);
  }
}

TEST(Bandai, StoredClipsReadBackBitExactAfterReopen) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  TempDir temp;
  const std::string path = temp.File("lib.mkb");
  BvhReader reader;
  auto motion = reader.ReadFile((dir / "dataset-1_run_happy_001.bvh").string());
  ASSERT_TRUE(motion.ok());
  int64_t id = 0;
  {
    auto library = Library::Open(path);
    ASSERT_TRUE(library.ok());
    auto skeleton_id = (*library)->PutSkeleton(motion->skeleton);
    ASSERT_TRUE(skeleton_id.ok());
    motion->clip.skeleton_id = *skeleton_id;
    auto clip_id = (*library)->PutClip(motion->clip);
    ASSERT_TRUE(clip_id.ok()) << clip_id.status().ToString();
    id = *clip_id;
  }
  auto library = Library::Open(path, {.create_if_missing = false, .read_only = true});
  ASSERT_TRUE(library.ok());
  auto clip = (*library)->ReadClip(id);
  ASSERT_TRUE(clip.ok());
  const Clip& a = motion->clip;
  const Clip& b = *clip;
  ASSERT_EQ(a.rotations.size(), b.rotations.size());
  ASSERT_EQ(a.translations.size(), b.translations.size());
  testing::ExpectSameBits(a.rotations, b.rotations, "rotations");
  testing::ExpectSameBits(a.translations, b.translations, "translations");
  testing::ExpectSameBits(a.root_positions, b.root_positions, "root positions");
  EXPECT_EQ(b.content_hash, a.content_hash);
}

}  // namespace
}  // namespace motionkb
