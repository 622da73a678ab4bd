// ResolveSkeletonReference (app/skeleton_reference.h): the one resolver of a JSON clip's
// skeleton reference for `motionkb import` (files beside the clip allowed) and the service
// (no files read), over a real library file.

#include "app/skeleton_reference.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "db/library.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// A chain of `joints` joints named J0, J1, ...: skeletons of different lengths never share a
// record.
Skeleton Chain(const std::string& name, int joints) {
  Skeleton skeleton;
  skeleton.name = name;
  for (int j = 0; j < joints; ++j) {
    Joint joint;
    joint.name = "J" + std::to_string(j);
    joint.parent = j - 1;
    joint.offset = glm::vec3(0.0f, j == 0 ? 1.0f : 0.1f, 0.0f);
    skeleton.joints.push_back(joint);
  }
  return skeleton;
}

constexpr const char* kSkeletonDocument = R"({"format": "motionkb-skeleton", "version": 1,
  "name": "from file", "joints": [{"name": "Root", "parent": null, "offset": [0, 1, 0]}]})";

class SkeletonReferenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto library = Library::Open(temp_.File("lib.mkb"));
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    library_ = std::move(*library);
    for (const auto& [name, joints, id] :
         {std::tuple{"alpha", 1, &alpha_}, {"twin", 2, &twin_a_}, {"twin", 3, &twin_b_}}) {
      auto stored = library_->PutSkeleton(Chain(name, joints));
      ASSERT_TRUE(stored.ok()) << stored.status().ToString();
      *id = *stored;
    }
    fs::create_directories(temp_.path() / "clips" / "rigs");
    temp_.Write("clips/rigs/body.skeleton.json", kSkeletonDocument);
    temp_.Write("outside.skeleton.json", kSkeletonDocument);
  }

  // As `motionkb import` resolves a reference in clips/walk.json.
  Result<Skeleton> FromImport(const std::string& reference) {
    return ResolveSkeletonReference(*library_, reference,
                                    SkeletonFileRoots{temp_.File("clips/walk.json"), ""});
  }
  // As the service resolves one: no files.
  Result<Skeleton> FromService(const std::string& reference) {
    return ResolveSkeletonReference(*library_, reference, std::nullopt);
  }

  testing::TempDir temp_;
  std::unique_ptr<Library> library_;
  int64_t alpha_ = 0, twin_a_ = 0, twin_b_ = 0;
};

TEST_F(SkeletonReferenceTest, AnIdOrAUniqueNameIsTheStoredRecordForBothShells) {
  for (const std::string& reference : {"#" + std::to_string(alpha_), std::to_string(alpha_)}) {
    for (const auto& skeleton : {FromImport(reference), FromService(reference)}) {
      ASSERT_TRUE(skeleton.ok()) << reference << ": " << skeleton.status().ToString();
      EXPECT_EQ(skeleton->id, alpha_) << reference;
      EXPECT_EQ(skeleton->name, "alpha");
    }
  }
  auto by_name = FromService("alpha");
  ASSERT_TRUE(by_name.ok()) << by_name.status().ToString();
  EXPECT_EQ(by_name->id, alpha_);
}

TEST_F(SkeletonReferenceTest, AMissingOrMalformedIdIsNamed) {
  auto missing = FromService("#99");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(), "no stored skeleton #99");
  EXPECT_EQ(FromImport("99").status().message(), "no stored skeleton #99");
  auto malformed = FromImport("#x1");
  EXPECT_EQ(malformed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(malformed.status().message(), "'#x1' is not a skeleton id (#12)");
  EXPECT_EQ(FromService("#0").status().message(), "'#0' is not a skeleton id (#12)");
}

TEST_F(SkeletonReferenceTest, TwoRecordsOfOneNameAskForTheId) {
  for (const auto& twin : {FromImport("twin"), FromService("twin")}) {
    EXPECT_EQ(twin.status().code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(twin.status().message(), "2 stored skeletons (#" + std::to_string(twin_a_) + ", #" +
                                           std::to_string(twin_b_) +
                                           ") are named 'twin'; refer to one by its id");
  }
}

TEST_F(SkeletonReferenceTest, AnUnknownNameSaysWhereItLooked) {
  auto from_import = FromImport("nobody");
  EXPECT_EQ(from_import.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(from_import.status().message(), "no file '" +
                                                (temp_.path() / "clips" / "nobody").string() +
                                                "' and no stored skeleton named 'nobody'");
  auto from_service = FromService("nobody");
  EXPECT_EQ(from_service.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(from_service.status().message(), "'nobody' is no stored skeleton's name");
}

TEST_F(SkeletonReferenceTest, OnlyTheImportReadsSkeletonFilesBelowTheClipsFolder) {
  auto read = FromImport("rigs/body.skeleton.json");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->name, "from file");
  EXPECT_EQ(read->joint_count(), 1);
  // The service refuses the same reference without reading it, and says why.
  auto refused = FromService("rigs/body.skeleton.json");
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("the service reads no skeleton files"),
            std::string::npos)
      << refused.status().message();
  // Nothing above the clip's folder, by '..' or by an absolute path.
  for (const std::string& reference :
       {std::string("../outside.skeleton.json"), temp_.File("outside.skeleton.json")}) {
    auto climbed = FromImport(reference);
    EXPECT_EQ(climbed.status().code(), StatusCode::kInvalidArgument) << reference;
    EXPECT_NE(climbed.status().message().find("skeleton reference '" + reference + "'"),
              std::string::npos)
        << climbed.status().message();
  }
  // --skeleton-dir is a second root.
  auto second_root = ResolveSkeletonReference(
      *library_, "outside.skeleton.json",
      SkeletonFileRoots{temp_.File("clips/walk.json"), temp_.path().string()});
  ASSERT_TRUE(second_root.ok()) << second_root.status().ToString();
  EXPECT_EQ(second_root->name, "from file");
}

}  // namespace
}  // namespace motionkb
