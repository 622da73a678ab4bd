// Our BVH reading agrees with independent readers: Assimp on every Bandai file, and three.js's
// BVHLoader on a synthetic rotation-only-root file (three.js adds position channels to
// OFFSET, so it is only a reference for files without non-root position channels).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "importers/bvh_reader.h"
#include "motion/forward_kinematics.h"
#include "tests/support/assimp_reference.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// World positions of every joint at every frame, in the file's units (not metres).
std::vector<glm::vec3> OurWorldPositionsInFileUnits(const ImportedMotion& motion) {
  const int joints = motion.skeleton.joint_count();
  std::vector<JointTransform> world(static_cast<size_t>(motion.clip.frame_count()) * joints);
  EXPECT_TRUE(ComputeWorldPoses(motion.skeleton, motion.clip, world).ok());
  std::vector<glm::vec3> positions(world.size());
  for (size_t i = 0; i < world.size(); ++i) {
    positions[i] = world[i].position / motion.skeleton.unit_scale;
  }
  return positions;
}

TEST(ReferenceReaders, AssimpAgreesOnEveryBandaiFileWithinATenthOfAMillimetre) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  ASSERT_EQ(files.size(), 174u);
  BvhReader reader;
  double worst_mm = 0.0;
  for (const fs::path& file : files) {
    auto motion = reader.ReadFile(file.string());
    ASSERT_TRUE(motion.ok()) << motion.status().ToString();
    testing::AssimpWorldPositions reference;
    std::string error;
    ASSERT_TRUE(testing::ReadAssimpWorldPositions(file.string(), 10, &reference, &error)) << error;
    const Skeleton& skeleton = motion->skeleton;
    const int joints = skeleton.joint_count();
    ASSERT_EQ(static_cast<int>(reference.joint_names.size()), joints) << file;
    std::vector<int> ours_of(joints);
    for (int r = 0; r < joints; ++r) {
      ours_of[r] = skeleton.FindJoint(reference.joint_names[r]);
      ASSERT_GE(ours_of[r], 0) << reference.joint_names[r];
    }
    const std::vector<glm::vec3> ours = OurWorldPositionsInFileUnits(*motion);
    ASSERT_GE(reference.frames.size(), static_cast<size_t>(motion->clip.frame_count() / 10));
    for (size_t i = 0; i < reference.frames.size(); ++i) {
      const int frame = reference.frames[i];
      for (int r = 0; r < joints; ++r) {
        const glm::vec3 theirs = reference.positions[i * joints + r];
        const glm::vec3 mine = ours[static_cast<size_t>(frame) * joints + ours_of[r]];
        // File units are centimetres here: 0.1 mm = 0.01 units, scaled to metres generally.
        const double distance_mm = glm::length(mine - theirs) * skeleton.unit_scale * 1000.0;
        worst_mm = std::max(worst_mm, distance_mm);
        ASSERT_LT(distance_mm, 0.1)
            << file << " frame " << frame << " joint " << reference.joint_names[r];
      }
    }
  }
  std::printf("worst distance from Assimp over 174 files, every 10th frame: %.5f mm\n", worst_mm);
}

TEST(ReferenceReaders, ThreeJsBvhLoaderAgreesOnARotationOnlyRootInZyxOrder) {
  const std::string file =
      (testing::SourceDir() / "tests" / "js" / "fixtures" / "zyx_rotation_only_root.bvh").string();
  nlohmann::json reference;
  std::string why;
  if (!testing::RunNodeScript("bvh_world_positions.mjs", {file}, {"three"}, &reference, &why)) {
    GTEST_SKIP() << why;
  }

  BvhReader reader;
  auto motion = reader.ReadFile(file);
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  const Skeleton& skeleton = motion->skeleton;
  const int joints = skeleton.joint_count();
  ASSERT_EQ(reference["joints"].size(), static_cast<size_t>(joints));
  ASSERT_EQ(reference["frame_count"].get<int>(), motion->clip.frame_count());
  const std::vector<glm::vec3> ours = OurWorldPositionsInFileUnits(*motion);
  for (const auto& frame : reference["frames"]) {
    const int f = frame["frame"].get<int>();
    for (int r = 0; r < joints; ++r) {
      const int j = skeleton.FindJoint(reference["joints"][r].get<std::string>());
      ASSERT_GE(j, 0);
      const auto& p = frame["positions"][r];
      const glm::vec3 theirs(p[0].get<float>(), p[1].get<float>(), p[2].get<float>());
      const glm::vec3 mine = ours[static_cast<size_t>(f) * joints + j];
      // Both in file units (about 1 unit = 1 cm): agree to a thousandth of a unit.
      EXPECT_LT(glm::length(mine - theirs), 1e-3f)
          << "frame " << f << " joint " << skeleton.joints[j].name;
    }
  }
}

}  // namespace
}  // namespace motionkb
